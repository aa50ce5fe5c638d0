# The symbolic world of task 'reach', measured in the continuous Drake world: fsa-evolve calibrate --task reach --samples 300 --seed 1 --check 100
# Each odd: successes of trials, the rate and its 95 % Wilson interval (fsa_evolve.calibration says what each counts).
format: fsa_evolve/calibration
version: 1
task: reach
provenance:
  command: fsa-evolve calibrate --task reach --samples 300 --seed 1 --check 100
  package_version: 0.1.0
  date: '2026-12-25'
  machine: x86_64, 2 cores
  samples: {push: 300}
  seed: 1
  unseen: 0
  refused: 0
  workers: 2
  wall_seconds: 282.0
  held_out:
    samples: {push: 100}
    first_sample: 1000000
    wall_seconds: 110.2
    push:
      physics: {rate: 0.7833, successes: 94, trials: 120, ci95: [0.7015, 0.8476]}
      symbolic: 0.7524
      calibration_ci95: [0.6109, 0.8548]
spread:
  x: [0.3505, 0.8494]
  y: [-0.5997, 0.1974]
push:
  distance_bins: [0.06, 0.095, 0.13, 0.165, 0.2]
  success_met:
  - {rate: 0.8421, successes: 48, trials: 57, ci95: [0.7264, 0.9146]}
  - {rate: 0.8276, successes: 48, trials: 58, ci95: [0.7109, 0.9036]}
  - {rate: 0.8448, successes: 49, trials: 58, ci95: [0.7307, 0.9162]}
  - {rate: 0.8448, successes: 49, trials: 58, ci95: [0.7307, 0.9162]}
  success_off_aim:
  - {rate: null, successes: 0, trials: 0, ci95: [0.0, 1.0]}
  - {rate: null, successes: 0, trials: 0, ci95: [0.0, 1.0]}
  - {rate: null, successes: 0, trials: 0, ci95: [0.0, 1.0]}
  - {rate: null, successes: 0, trials: 0, ci95: [0.0, 1.0]}
  success_short:
  - {rate: 0.7647, successes: 13, trials: 17, ci95: [0.5274, 0.9044]}
  - {rate: 0.9091, successes: 10, trials: 11, ci95: [0.6226, 0.9838]}
  - {rate: 0.8, successes: 12, trials: 15, ci95: [0.5481, 0.9295]}
  - {rate: 0.8182, successes: 9, trials: 11, ci95: [0.523, 0.9486]}
  success_unmet:
  - {rate: null, successes: 0, trials: 0, ci95: [0.0, 1.0]}
  - {rate: null, successes: 0, trials: 0, ci95: [0.0, 1.0]}
  - {rate: 0.0, successes: 0, trials: 6, ci95: [0.0, 0.3903]}
  - {rate: 0.0, successes: 0, trials: 9, ci95: [0.0, 0.2991]}
  success_retry:
  - {rate: 0.4615, successes: 6, trials: 13, ci95: [0.2321, 0.7086]}
  - {rate: 0.7273, successes: 8, trials: 11, ci95: [0.4344, 0.9025]}
  - {rate: 0.3333, successes: 6, trials: 18, ci95: [0.1628, 0.5625]}
  - {rate: 0.1, successes: 2, trials: 20, ci95: [0.0279, 0.301]}
  topple:
  - {rate: 0.0, successes: 0, trials: 13, ci95: [0.0, 0.2281]}
  - {rate: 0.0, successes: 0, trials: 11, ci95: [0.0, 0.2588]}
  - {rate: 0.0, successes: 0, trials: 18, ci95: [0.0, 0.1759]}
  - {rate: 0.0, successes: 0, trials: 20, ci95: [0.0, 0.1611]}
grasp:
  success_met: {rate: null, successes: 0, trials: 0, ci95: [0.0, 1.0]}
  success_off_aim: {rate: null, successes: 0, trials: 0, ci95: [0.0, 1.0]}
  success_short: {rate: null, successes: 0, trials: 0, ci95: [0.0, 1.0]}
  success_unmet: {rate: null, successes: 0, trials: 0, ci95: [0.0, 1.0]}
  success_retry: {rate: null, successes: 0, trials: 0, ci95: [0.0, 1.0]}
  topple: {rate: null, successes: 0, trials: 0, ci95: [0.0, 1.0]}
place:
  success_met: {rate: null, successes: 0, trials: 0, ci95: [0.0, 1.0]}
  success_off_aim: {rate: null, successes: 0, trials: 0, ci95: [0.0, 1.0]}
  success_short: {rate: null, successes: 0, trials: 0, ci95: [0.0, 1.0]}
  success_unmet: {rate: null, successes: 0, trials: 0, ci95: [0.0, 1.0]}
  success_retry: {rate: null, successes: 0, trials: 0, ci95: [0.0, 1.0]}
  let_go: {rate: null, successes: 0, trials: 0, ci95: [0.0, 1.0]}
  topple_top: {rate: null, successes: 0, trials: 0, ci95: [0.0, 1.0]}
  topple_bottom: {rate: null, successes: 0, trials: 0, ci95: [0.0, 1.0]}
