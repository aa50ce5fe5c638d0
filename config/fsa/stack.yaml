format: fsa_evolve/skill_fsa
version: 1
task: stack
start: place_1
outcomes: [succeeded, failed]
states:
  place_1:
    skill: place
    params: []
    transitions: {failed: fsa_reach_1, succeeded: succeeded}
  fsa_reach_1:
    skill: fsa:reach.yaml
    params: []
    transitions: {failed: failed, succeeded: check_reachable_1, timeout: place_1}
  check_reachable_1:
    skill: check_reachable
    params: [0.20674643400314782]
    transitions: {reachable: succeeded, unreachable: detect_1}
  detect_1:
    skill: detect
    params: []
    transitions: {failed: detect_1, succeeded: grasp_1}
  grasp_1:
    skill: grasp
    params: []
    transitions: {failed: nn_move_1, succeeded: place_1}
  nn_move_1:
    skill: nn_move
    params: [0.476276366505065, 0.4382544300073395, 0.5389882346998208, 0.5068649610124623, 0.4737809038602912,
      0.5625758530239983, 0.5178761371149787, 0.49288564298419413, 0.5042176357837503, 0.6134779987973384,
      0.5679785316373637, 0.520614343967235, 0.5250845191112118, 0.46479503198924604, 0.4592689090299899,
      0.42898655928319457, 0.5384714744601107, 0.47620971396742995, 0.4106059576406243, 0.46179676088653177,
      0.5010850896916687, 0.4391595569613059, 0.5275705626265215, 0.5390660799065904, 0.5565667393489429,
      0.5090172834782483, 0.41761717560116807, 0.5313226695035758, 0.5299372889487348, 0.4925754708561645,
      0.4001250175036069, 0.5929731164418652, 0.4444075867931339, 0.48761534675854235, 0.5303565046506837,
      0.41351066099626427, 0.5110867012103473, 0.5684530503693527, 0.48911933861917173, 0.4224084624051845]
    transitions: {collided: detect_1, failed: grasp_1, succeeded: fsa_reach_1}
provenance: {package_version: 0.1.0, task: stack, seed: 8, generation: 70, fitness: 0.01, final: true,
  stop_reason: target, confirmed_success_rate: 0.95, confirmed_trials: 100, settings: 'config/stack.yaml
    (20 trials per evaluation, stall 150)', evolved_with: reachability map v1, symbolic_success_395: 0.906,
  symbolic_success_200: 0.9, symbolic_success_395_map_v1: 0.972, symbolic_success_200_map_v1: 0.965, drake_success_50: 0.96,
  chosen: 'the best in Drake of the 5 of 10 seeds validated there (seeds 1, 2, 7, 8, 9: 90, 82, 88, 96,
    82 %)', drake_success_50_lagged_contact: 1.0, drake_contact_of_drake_success_50: sap,
  calibrated_success_100: 0.91, calibrated: 'in the world calibrated by stack.yaml, calling the reach FSA evolved there:
    91 of 100 scenarios (streams (11, k)); the figures before were measured in the uncalibrated world'}
