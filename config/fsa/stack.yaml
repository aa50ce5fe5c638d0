format: fsa_evolve/skill_fsa
version: 1
task: stack
start: detect_1
outcomes: [succeeded, failed]
states:
  detect_1:
    skill: detect
    params: []
    transitions: {failed: detect_2, succeeded: detect_2}
  detect_2:
    skill: detect
    params: []
    transitions: {failed: detect_2, succeeded: grasp_1}
  grasp_1:
    skill: grasp
    params: []
    transitions: {failed: nn_move_1, succeeded: place_1}
  nn_move_1:
    skill: nn_move
    params: [0.47116169304103067, 0.5278636686820621, 0.49794495410996814, 0.4816235603152873, 0.5200018428434856,
      0.541488929584532, 0.4845476592324041, 0.5144728137879921, 0.4651121116635714, 0.5401828629360479,
      0.5357965171757663, 0.5354447534016722, 0.48429234292859363, 0.4866142858890572, 0.49603831283310584,
      0.5356841983710892, 0.47338950949883585, 0.5177701996246388, 0.49565291392612487, 0.5015857781326303,
      0.49164406033584185, 0.5255684834363871, 0.5074835029489304, 0.5462902829374937, 0.45243301871476993,
      0.5369097833655039, 0.5276643668597606, 0.45288157175655314, 0.5036574088181822, 0.46806528009686166,
      0.47025549467730027, 0.5170785530468544, 0.50752538246251, 0.4757516784497031, 0.4925779100809141,
      0.4538869691244493, 0.49158123914832064, 0.543337638848195, 0.5494497501458872, 0.47083861139300937]
    transitions: {collided: fsa_reach_1, failed: detect_1, succeeded: place_1}
  place_1:
    skill: place
    params: []
    transitions: {failed: fsa_reach_1, succeeded: succeeded}
  fsa_reach_1:
    skill: fsa:reach.yaml
    params: []
    transitions: {failed: check_reachable_1, succeeded: detect_2, timeout: place_1}
  check_reachable_1:
    skill: check_reachable
    params: [0.7301094701387616]
    transitions: {reachable: nn_move_1, unreachable: check_reachable_1}
provenance: {package_version: 0.1.0, task: stack, seed: 1, world: 'symbolic, calibrated by stack.yaml',
  generation: 299, fitness: 0.021500000000000002, final: true, stop_reason: generations, confirmed_success_rate: 0.888,
  confirmed_trials: 1000,
  chosen: 'the only run: seed 1 with the task defaults, not chosen among several; no FSA passed the stop test for 95 % in 300 generations, and the race of the finalists chose this one'}
