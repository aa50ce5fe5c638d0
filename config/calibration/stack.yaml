# The symbolic world of task 'stack_approach', measured in the continuous Drake world: fsa-evolve calibrate --task stack_approach --samples 160 --seed 1 --check 40
# Each odd: successes of trials, the rate and its 95 % Wilson interval (fsa_evolve.calibration says what each counts).
format: fsa_evolve/calibration
version: 1
task: stack_approach
provenance:
  command: fsa-evolve calibrate --task stack_approach --samples 160 --seed 1 --check 40
  package_version: 0.1.0
  date: '2026-12-25'
  machine: x86_64, 2 cores
  samples: {push: 160, grasp: 160}
  seed: 1
  unseen: 0
  refused: 0
  workers: 2
  wall_seconds: 338.5
  held_out:
    samples: {push: 40, grasp: 40}
    first_sample: 1000000
    wall_seconds: 76.0
    push:
      physics: {rate: 0.7292, successes: 35, trials: 48, ci95: [0.59, 0.8343]}
      symbolic: 0.7475
      calibration_ci95: [0.5475, 0.8717]
    grasp:
      physics: {rate: 0.7391, successes: 34, trials: 46, ci95: [0.5974, 0.844]}
      symbolic: 0.7763
      calibration_ci95: [0.7121, 0.8187]
    place:
      physics: {rate: 0.2143, successes: 12, trials: 56, ci95: [0.1271, 0.3382]}
      symbolic: 0.205
      calibration_ci95: [0.1608, 0.2589]
spread:
  x: [0.2205, 0.9536]
  y: [-1.851, 1.259]
push:
  distance_bins: [0.06, 0.095, 0.13, 0.165, 0.2]
  success_met:
  - {rate: 0.8947, successes: 34, trials: 38, ci95: [0.7587, 0.9583]}
  - {rate: 0.8667, successes: 26, trials: 30, ci95: [0.7032, 0.9469]}
  - {rate: 0.6667, successes: 18, trials: 27, ci95: [0.4782, 0.8136]}
  - {rate: 0.875, successes: 28, trials: 32, ci95: [0.7193, 0.9503]}
  success_off_aim:
  - {rate: null, successes: 0, trials: 0, ci95: [0.0, 1.0]}
  - {rate: null, successes: 0, trials: 0, ci95: [0.0, 1.0]}
  - {rate: null, successes: 0, trials: 0, ci95: [0.0, 1.0]}
  - {rate: null, successes: 0, trials: 0, ci95: [0.0, 1.0]}
  success_short:
  - {rate: 0.6, successes: 3, trials: 5, ci95: [0.2307, 0.8824]}
  - {rate: 1.0, successes: 4, trials: 4, ci95: [0.5101, 1.0]}
  - {rate: 1.0, successes: 6, trials: 6, ci95: [0.6097, 1.0]}
  - {rate: 0.75, successes: 3, trials: 4, ci95: [0.3006, 0.9544]}
  success_unmet:
  - {rate: null, successes: 0, trials: 0, ci95: [0.0, 1.0]}
  - {rate: 0.0, successes: 0, trials: 2, ci95: [0.0, 0.6576]}
  - {rate: 0.0, successes: 0, trials: 3, ci95: [0.0, 0.5615]}
  - {rate: 0.0, successes: 0, trials: 9, ci95: [0.0, 0.2991]}
  success_retry:
  - {rate: 0.6667, successes: 4, trials: 6, ci95: [0.3, 0.9032]}
  - {rate: 0.6667, successes: 4, trials: 6, ci95: [0.3, 0.9032]}
  - {rate: 0.4167, successes: 5, trials: 12, ci95: [0.1933, 0.6805]}
  - {rate: 0.2857, successes: 4, trials: 14, ci95: [0.1172, 0.5465]}
  topple:
  - {rate: 0.0, successes: 0, trials: 6, ci95: [0.0, 0.3903]}
  - {rate: 0.0, successes: 0, trials: 6, ci95: [0.0, 0.3903]}
  - {rate: 0.0, successes: 0, trials: 12, ci95: [0.0, 0.2425]}
  - {rate: 0.0, successes: 0, trials: 14, ci95: [0.0, 0.2153]}
grasp:
  success_met: {rate: 0.9919, successes: 123, trials: 124, ci95: [0.9557, 0.9986]}
  success_off_aim: {rate: null, successes: 0, trials: 0, ci95: [0.0, 1.0]}
  success_short: {rate: 1.0, successes: 10, trials: 10, ci95: [0.7225, 1.0]}
  success_unmet: {rate: 0.0769, successes: 2, trials: 26, ci95: [0.0214, 0.2414]}
  success_retry: {rate: 0.08, successes: 2, trials: 25, ci95: [0.0222, 0.2497]}
  topple: {rate: 0.0, successes: 0, trials: 25, ci95: [0.0, 0.1332]}
place:
  success_met: {rate: 1.0, successes: 27, trials: 27, ci95: [0.8754, 1.0]}
  success_off_aim: {rate: null, successes: 0, trials: 0, ci95: [0.0, 1.0]}
  success_short: {rate: 1.0, successes: 8, trials: 8, ci95: [0.6756, 1.0]}
  success_unmet: {rate: 0.0686, successes: 7, trials: 102, ci95: [0.0336, 0.1349]}
  success_retry: {rate: 0.0105, successes: 1, trials: 95, ci95: [0.0019, 0.0572]}
  let_go: {rate: 0.0, successes: 0, trials: 95, ci95: [0.0, 0.0389]}
  topple_top: {rate: null, successes: 0, trials: 0, ci95: [0.0, 1.0]}
  topple_bottom: {rate: null, successes: 0, trials: 0, ci95: [0.0, 1.0]}
