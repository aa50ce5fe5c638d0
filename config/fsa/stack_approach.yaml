format: fsa_evolve/skill_fsa
version: 1
task: stack_approach
start: detect_1
outcomes: [succeeded, failed]
states:
  detect_1:
    skill: detect
    params: []
    transitions: {failed: approach_1, succeeded: approach_1}
  approach_1:
    skill: approach
    params: [0.29662495624773577, 0.05844464599761112]
    transitions: {collided: approach_1, failed: detect_1, succeeded: place_1}
  place_1:
    skill: place
    params: []
    transitions: {failed: detect_2, succeeded: succeeded}
  detect_2:
    skill: detect
    params: []
    transitions: {failed: grasp_1, succeeded: grasp_1}
  grasp_1:
    skill: grasp
    params: []
    transitions: {failed: approach_1, succeeded: detect_2}
provenance: {package_version: 0.1.0, task: stack_approach, seed: 3, world: 'symbolic, calibrated by stack.yaml',
  generation: 33, fitness: 0.008, final: true, stop_reason: target, confirmed_success_rate: 0.98, confirmed_trials: 100,
  chosen: 'seeds 1 to 4 evolved, all met the target; validated in-process in Drake on 40 scenarios (seed 7): seed 1 24, 2 28, 3 30, 4 29 successes (the FSA shipped before, evolved in the world calibrated before the push fixes: 36); seed 3 chosen'}
