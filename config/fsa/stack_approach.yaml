format: fsa_evolve/skill_fsa
version: 1
task: stack_approach
start: detect_1
outcomes: [succeeded, failed]
states:
  detect_1:
    skill: detect
    params: []
    transitions: {failed: detect_1, succeeded: grasp_1}
  grasp_1:
    skill: grasp
    params: []
    transitions: {failed: approach_1, succeeded: place_1}
  approach_1:
    skill: approach
    params: [0.5036562814464631, 0.44324195505655606]
    transitions: {collided: approach_1, failed: approach_1, succeeded: place_1}
  place_1:
    skill: place
    params: []
    transitions: {failed: detect_1, succeeded: succeeded}
provenance: {package_version: 0.1.0, task: stack_approach, seed: 8, generation: 104, fitness: 0.008, final: true,
  stop_reason: target, confirmed_success_rate: 0.99, confirmed_trials: 100, settings: 'config/stack_approach.yaml
    (20 trials per evaluation, target 0.015, stall 150)', evolved_with: reachability map v2, symbolic_success_395: 0.982,
  symbolic_success_200: 0.99, drake_success_50: 0.98, chosen: 'the best in Drake of 10 seeds (90 to 98
    %), also at least 98 % on 200 symbolic scenarios', drake_success_200_lagged_contact: 0.995, drake_contact_of_drake_success_50: sap}
