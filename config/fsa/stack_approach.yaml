format: fsa_evolve/skill_fsa
version: 1
task: stack_approach
start: fsa_reach_1
outcomes: [succeeded, failed]
states:
  fsa_reach_1:
    skill: fsa:reach.yaml
    params: []
    transitions: {failed: grasp_1, succeeded: detect_1, timeout: place_1}
  grasp_1:
    skill: grasp
    params: []
    transitions: {failed: place_1, succeeded: place_1}
  detect_1:
    skill: detect
    params: []
    transitions: {failed: detect_1, succeeded: grasp_1}
  place_1:
    skill: place
    params: []
    transitions: {failed: place_2, succeeded: succeeded}
  place_2:
    skill: place
    params: []
    transitions: {failed: approach_1, succeeded: place_2}
  approach_1:
    skill: approach
    params: [0.22106120523075534, 0.33333704284949134]
    transitions: {collided: fsa_reach_1, failed: approach_1, succeeded: detect_1}
provenance: {package_version: 0.1.0, task: stack_approach, seed: 1, world: 'symbolic, calibrated by stack.yaml',
  generation: 299, fitness: 0.008, final: true, stop_reason: generations, confirmed_success_rate: 0.95,
  confirmed_trials: 100, chosen: 'evolved with the defaults (300 generations) in the world of the stack calibration measured on the robot skills that raise a low tool and grip a box square; in-process in Drake on 40 scenarios (seed 7): 39 of 40, as in the symbolic world; the only seed evolved and validated so'}
