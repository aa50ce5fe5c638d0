format: fsa_evolve/skill_fsa
version: 1
task: stack
start: fsa_reach_1
outcomes: [succeeded, failed]
states:
  fsa_reach_1:
    skill: fsa:reach.yaml
    params: []
    transitions: {failed: place_1, succeeded: detect_1, timeout: fsa_reach_2}
  place_1:
    skill: place
    params: []
    transitions: {failed: fsa_reach_2, succeeded: succeeded}
  detect_1:
    skill: detect
    params: []
    transitions: {failed: fsa_reach_2, succeeded: grasp_1}
  fsa_reach_2:
    skill: fsa:reach.yaml
    params: []
    transitions: {failed: fsa_reach_2, succeeded: detect_1, timeout: place_1}
  grasp_1:
    skill: grasp
    params: []
    transitions: {failed: nn_move_1, succeeded: nn_move_1}
  nn_move_1:
    skill: nn_move
    params: [0.5603232080315528, 0.3908283539219092, 0.39824869068212587, 0.4767006508487619, 0.33107145405065064,
      0.39938055415521656, 0.6789852404146108, 0.687833378347079, 0.7551971994032477, 0.4354409154910253,
      0.43555375613082065, 0.5038919750384397, 0.5212863126378731, 0.5155468863758533, 0.5151099722283231,
      0.4279649252039964, 0.4657791824270536, 0.4559326824904908, 0.6085783333659206, 0.45087885428409225,
      0.6734860080429554, 0.5568685604871754, 0.4857259459016096, 0.38682154653848044, 0.4353457676760614,
      0.42531922715931264, 0.3835641185392743, 0.48194348009907484, 0.27575034658928266, 0.30624508551868485,
      0.373642517820083, 0.4899095773553425, 0.5361678632931202, 0.41036044055544996, 0.43179496401717116,
      0.5717048320209916, 0.6469116531277493, 0.46457840138135703, 0.46582244163763686, 0.5013699133779357]
    transitions: {collided: nn_move_1, failed: grasp_1, succeeded: fsa_reach_1}
provenance: {package_version: 0.1.0, task: stack, seed: 3, generation: 76, fitness: 0.008, final: true,
  stop_reason: target, confirmed_success_rate: 0.96, confirmed_trials: 100, renamed_from: 'state names
    of the run''s best.yaml (fsa:reach.yaml_k -> fsa_reach_k)'}
