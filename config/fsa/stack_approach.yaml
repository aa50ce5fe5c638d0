format: fsa_evolve/skill_fsa
version: 1
task: stack_approach
start: grasp_1
outcomes: [succeeded, failed]
states:
  grasp_1:
    skill: grasp
    params: []
    transitions: {failed: approach_1, succeeded: detect_1}
  approach_1:
    skill: approach
    params: [0.17748307695060758, 0.6594575612611971]
    transitions: {collided: detect_1, failed: detect_1, succeeded: fsa_reach_1}
  detect_1:
    skill: detect
    params: []
    transitions: {failed: detect_1, succeeded: place_1}
  fsa_reach_1:
    skill: fsa:reach.yaml
    params: []
    transitions: {failed: failed, succeeded: fsa_reach_2, timeout: detect_1}
  place_1:
    skill: place
    params: []
    transitions: {failed: grasp_1, succeeded: succeeded}
  fsa_reach_2:
    skill: fsa:reach.yaml
    params: []
    transitions: {failed: grasp_1, succeeded: detect_1, timeout: approach_1}
provenance: {package_version: 0.1.0, task: stack_approach, seed: 1, world: 'symbolic, calibrated by stack.yaml',
  generation: 299, fitness: 0.008, final: true, stop_reason: generations, confirmed_success_rate: 0.923,
  confirmed_trials: 1000,
  chosen: 'the only run: seed 1 with the task defaults, not chosen among several; no FSA passed the stop test for 98 % in 300 generations, and the race of the finalists chose this one'}
