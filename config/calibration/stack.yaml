# The symbolic world of task 'stack_approach', measured in the continuous Drake world: fsa-evolve calibrate --task stack_approach --samples 160 --seed 1 --check 40
# Each odd: successes of trials, the rate and its 95 % Wilson interval (fsa_evolve.calibration says what each counts).
format: fsa_evolve/calibration
version: 1
task: stack_approach
provenance:
  command: fsa-evolve calibrate --task stack_approach --samples 160 --seed 1 --check 40
  package_version: 0.1.0
  date: '2026-12-20'
  machine: x86_64, 2 cores
  samples: {push: 160, grasp: 160}
  seed: 1
  unseen: 0
  refused: 0
  workers: 2
  wall_seconds: 294.6
  held_out:
    samples: {push: 40, grasp: 40}
    first_sample: 1000000
    wall_seconds: 78.7
    push:
      physics: {rate: 0.7083, successes: 34, trials: 48, ci95: [0.5682, 0.8176]}
      symbolic: 0.6135
      calibration_ci95: [0.4403, 0.7903]
    grasp:
      physics: {rate: 0.7391, successes: 34, trials: 46, ci95: [0.5974, 0.844]}
      symbolic: 0.7441
      calibration_ci95: [0.6589, 0.8025]
    place:
      physics: {rate: 0.2222, successes: 12, trials: 54, ci95: [0.132, 0.3494]}
      symbolic: 0.2135
      calibration_ci95: [0.1636, 0.2665]
spread:
  x: [0.2205, 0.9536]
  y: [-1.851, 1.259]
push:
  distance_bins: [0.06, 0.095, 0.13, 0.165, 0.2]
  success_met:
  - {rate: 0.7895, successes: 30, trials: 38, ci95: [0.6365, 0.8893]}
  - {rate: 0.7333, successes: 22, trials: 30, ci95: [0.5555, 0.8582]}
  - {rate: 0.7407, successes: 20, trials: 27, ci95: [0.5532, 0.8683]}
  - {rate: 0.7188, successes: 23, trials: 32, ci95: [0.5463, 0.8444]}
  success_off_aim:
  - {rate: null, successes: 0, trials: 0, ci95: [0.0, 1.0]}
  - {rate: null, successes: 0, trials: 0, ci95: [0.0, 1.0]}
  - {rate: null, successes: 0, trials: 0, ci95: [0.0, 1.0]}
  - {rate: null, successes: 0, trials: 0, ci95: [0.0, 1.0]}
  success_short:
  - {rate: 0.6, successes: 3, trials: 5, ci95: [0.2307, 0.8824]}
  - {rate: 0.5, successes: 2, trials: 4, ci95: [0.15, 0.85]}
  - {rate: 0.5, successes: 3, trials: 6, ci95: [0.1876, 0.8124]}
  - {rate: 0.75, successes: 3, trials: 4, ci95: [0.3006, 0.9544]}
  success_unmet:
  - {rate: null, successes: 0, trials: 0, ci95: [0.0, 1.0]}
  - {rate: 0.0, successes: 0, trials: 2, ci95: [0.0, 0.6576]}
  - {rate: 0.0, successes: 0, trials: 3, ci95: [0.0, 0.5615]}
  - {rate: 0.0, successes: 0, trials: 9, ci95: [0.0, 0.2991]}
  success_retry:
  - {rate: 0.6667, successes: 6, trials: 9, ci95: [0.3542, 0.8794]}
  - {rate: 0.5, successes: 4, trials: 8, ci95: [0.2152, 0.7848]}
  - {rate: 0.1429, successes: 1, trials: 7, ci95: [0.0257, 0.5131]}
  - {rate: 0.0714, successes: 1, trials: 14, ci95: [0.0127, 0.3147]}
  topple:
  - {rate: 0.1, successes: 1, trials: 10, ci95: [0.0179, 0.4042]}
  - {rate: 0.3333, successes: 4, trials: 12, ci95: [0.1381, 0.6094]}
  - {rate: 0.4615, successes: 6, trials: 13, ci95: [0.2321, 0.7086]}
  - {rate: 0.2632, successes: 5, trials: 19, ci95: [0.1181, 0.4879]}
grasp:
  success_met: {rate: 0.9274, successes: 115, trials: 124, ci95: [0.8678, 0.9613]}
  success_off_aim: {rate: null, successes: 0, trials: 0, ci95: [0.0, 1.0]}
  success_short: {rate: 1.0, successes: 10, trials: 10, ci95: [0.7225, 1.0]}
  success_unmet: {rate: 0.0769, successes: 2, trials: 26, ci95: [0.0214, 0.2414]}
  success_retry: {rate: 0.1562, successes: 5, trials: 32, ci95: [0.0686, 0.3175]}
  topple: {rate: 0.0303, successes: 1, trials: 33, ci95: [0.0054, 0.1532]}
place:
  success_met: {rate: 1.0, successes: 25, trials: 25, ci95: [0.8668, 1.0]}
  success_off_aim: {rate: null, successes: 0, trials: 0, ci95: [0.0, 1.0]}
  success_short: {rate: 1.0, successes: 7, trials: 7, ci95: [0.6457, 1.0]}
  success_unmet: {rate: 0.07, successes: 7, trials: 100, ci95: [0.0343, 0.1375]}
  success_retry: {rate: 0.0108, successes: 1, trials: 93, ci95: [0.0019, 0.0584]}
  let_go: {rate: 0.0, successes: 0, trials: 93, ci95: [0.0, 0.0397]}
  topple_top: {rate: null, successes: 0, trials: 0, ci95: [0.0, 1.0]}
  topple_bottom: {rate: null, successes: 0, trials: 0, ci95: [0.0, 1.0]}
