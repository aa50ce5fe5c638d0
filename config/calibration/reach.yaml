# The symbolic world of task 'reach', measured in the continuous Drake world: fsa-evolve calibrate --task reach --samples 300 --seed 1 --check 100
# Each odd: successes of trials, the rate and its 95 % Wilson interval (fsa_evolve.calibration says what each counts).
format: fsa_evolve/calibration
version: 1
task: reach
provenance:
  command: fsa-evolve calibrate --task reach --samples 300 --seed 1 --check 100
  package_version: 0.1.0
  date: '2026-12-20'
  machine: x86_64, 2 cores
  samples: {push: 300}
  seed: 1
  unseen: 0
  refused: 0
  workers: 2
  wall_seconds: 297.9
  held_out:
    samples: {push: 100}
    first_sample: 1000000
    wall_seconds: 102.4
    push:
      physics: {rate: 0.5812, successes: 68, trials: 117, ci95: [0.4906, 0.6666]}
      symbolic: 0.6127
      calibration_ci95: [0.4783, 0.7493]
spread:
  x: [0.3505, 0.8572]
  y: [-0.5997, 0.1978]
push:
  distance_bins: [0.06, 0.095, 0.13, 0.165, 0.2]
  success_met:
  - {rate: 0.7544, successes: 43, trials: 57, ci95: [0.629, 0.8477]}
  - {rate: 0.8448, successes: 49, trials: 58, ci95: [0.7307, 0.9162]}
  - {rate: 0.6552, successes: 38, trials: 58, ci95: [0.5267, 0.7644]}
  - {rate: 0.569, successes: 33, trials: 58, ci95: [0.4412, 0.6882]}
  success_off_aim:
  - {rate: null, successes: 0, trials: 0, ci95: [0.0, 1.0]}
  - {rate: null, successes: 0, trials: 0, ci95: [0.0, 1.0]}
  - {rate: null, successes: 0, trials: 0, ci95: [0.0, 1.0]}
  - {rate: null, successes: 0, trials: 0, ci95: [0.0, 1.0]}
  success_short:
  - {rate: 0.5294, successes: 9, trials: 17, ci95: [0.3096, 0.7383]}
  - {rate: 0.6364, successes: 7, trials: 11, ci95: [0.3538, 0.8483]}
  - {rate: 0.8667, successes: 13, trials: 15, ci95: [0.6212, 0.9626]}
  - {rate: 0.6364, successes: 7, trials: 11, ci95: [0.3538, 0.8483]}
  success_unmet:
  - {rate: null, successes: 0, trials: 0, ci95: [0.0, 1.0]}
  - {rate: null, successes: 0, trials: 0, ci95: [0.0, 1.0]}
  - {rate: 0.0, successes: 0, trials: 6, ci95: [0.0, 0.3903]}
  - {rate: 0.0, successes: 0, trials: 9, ci95: [0.0, 0.2991]}
  success_retry:
  - {rate: 0.4444, successes: 8, trials: 18, ci95: [0.2456, 0.6628]}
  - {rate: 0.5, successes: 5, trials: 10, ci95: [0.2366, 0.7634]}
  - {rate: 0.3333, successes: 6, trials: 18, ci95: [0.1628, 0.5625]}
  - {rate: 0.0556, successes: 1, trials: 18, ci95: [0.0099, 0.2576]}
  topple:
  - {rate: 0.1818, successes: 4, trials: 22, ci95: [0.0731, 0.3852]}
  - {rate: 0.2308, successes: 3, trials: 13, ci95: [0.0818, 0.5026]}
  - {rate: 0.3571, successes: 10, trials: 28, ci95: [0.2071, 0.5417]}
  - {rate: 0.5, successes: 19, trials: 38, ci95: [0.3485, 0.6515]}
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
