format: fsa_evolve/skill_fsa
version: 1
task: stack
start: grasp_1
outcomes: [succeeded, failed]
states:
  grasp_1:
    skill: grasp
    params: []
    transitions: {failed: fsa_reach_1, succeeded: fsa_reach_1}
  fsa_reach_1:
    skill: fsa:reach.yaml
    params: []
    transitions: {failed: detect_1, succeeded: detect_2, timeout: place_1}
  detect_1:
    skill: detect
    params: []
    transitions: {failed: detect_1, succeeded: fsa_reach_1}
  detect_2:
    skill: detect
    params: []
    transitions: {failed: grasp_2, succeeded: nn_move_1}
  place_1:
    skill: place
    params: []
    transitions: {failed: grasp_1, succeeded: succeeded}
  grasp_2:
    skill: grasp
    params: []
    transitions: {failed: grasp_1, succeeded: grasp_1}
  nn_move_1:
    skill: nn_move
    params: [0.5402920381525438, 0.3844761663531966, 0.4695941843361283, 0.5787847324521518, 0.40838576947956073,
      0.43921830406732637, 0.6801727114896309, 0.5731224888882109, 0.6228803457413395, 0.4247867138075341,
      0.39586121181065453, 0.6606086841184796, 0.5039396297642961, 0.4052183185894395, 0.4109453876465125,
      0.7409980189052889, 0.43101013680154526, 0.5051411902815801, 0.45702302756017943, 0.6206853341936657,
      0.34266975768547225, 0.5368286817769207, 0.49702658483513934, 0.4903919696833831, 0.6554886643934459,
      0.34973539383612673, 0.4748005410668701, 0.5390512556736738, 0.5543957642371615, 0.5069756107836305,
      0.36852530001884837, 0.6740425436523997, 0.5297392977853661, 0.683165391035376, 0.4099353220992886,
      0.3630557062416097, 0.4800628253690832, 0.4772254343432366, 0.47389315923041, 0.3543458198238507]
    transitions: {collided: grasp_1, failed: nn_move_1, succeeded: grasp_2}
provenance: {package_version: 0.1.0, task: stack, seed: 2, generation: 127, fitness: 0.0105, final: true,
  stop_reason: target, confirmed_success_rate: 0.99, confirmed_trials: 100,
  settings: 'config/stack.yaml (20 trials per evaluation, stall 150)', symbolic_success_395: 0.987,
  drake_success_50: 0.82}
