format: fsa_evolve/skill_fsa
version: 1
task: stack
start: grasp_1
outcomes: [succeeded, failed]
states:
  grasp_1:
    skill: grasp
    params: []
    transitions: {failed: grasp_2, succeeded: fsa_move_to_grasp_1}
  grasp_2:
    skill: grasp
    params: []
    transitions: {failed: fsa_move_to_grasp_1, succeeded: place_1}
  fsa_move_to_grasp_1:
    skill: fsa:move_to_grasp.yaml
    params: []
    transitions: {failed: detect_1, succeeded: place_1, timeout: place_1}
  place_1:
    skill: place
    params: []
    transitions: {failed: grasp_2, succeeded: grasp_3}
  detect_1:
    skill: detect
    params: []
    transitions: {failed: detect_1, succeeded: failed}
  grasp_3:
    skill: grasp
    params: []
    transitions: {failed: succeeded, succeeded: grasp_1}
provenance: {package_version: 0.1.0, task: stack, seed: 1, world: 'symbolic, calibrated by stack.yaml',
  generation: 6, fitness: 0.017, final: true, stop_reason: target, confirmed_success_rate: 1.0, confirmed_trials: 100,
  chosen: 'the only run: seed 1 with the task defaults, not chosen among several; its stop test passed 298 of 300 fresh scenarios'}
