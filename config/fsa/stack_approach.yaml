format: fsa_evolve/skill_fsa
version: 1
task: stack_approach
start: grasp_1
outcomes: [succeeded, failed]
states:
  grasp_1:
    skill: grasp
    params: []
    transitions: {failed: place_1, succeeded: place_1}
  place_1:
    skill: place
    params: []
    transitions: {failed: approach_1, succeeded: succeeded}
  approach_1:
    skill: approach
    params: [0.43446544574365303, 0.23611213750667603]
    transitions: {collided: grasp_1, failed: place_2, succeeded: detect_1}
  place_2:
    skill: place
    params: []
    transitions: {failed: detect_2, succeeded: detect_1}
  detect_1:
    skill: detect
    params: []
    transitions: {failed: detect_1, succeeded: grasp_1}
  detect_2:
    skill: detect
    params: []
    transitions: {failed: place_1, succeeded: approach_1}
provenance: {package_version: 0.1.0, task: stack_approach, seed: 1, world: 'symbolic, calibrated by stack.yaml',
  generation: 56, fitness: 0.01, final: true, stop_reason: target, confirmed_success_rate: 1.0, confirmed_trials: 100,
  chosen: 'seeds 1 and 2 evolved, both met the target; the better on 395 fresh symbolic scenarios (seed 1): seed 1
    99.0 %, seed 2 98.0 %'}
