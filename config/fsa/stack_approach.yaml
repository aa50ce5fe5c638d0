format: fsa_evolve/skill_fsa
version: 1
task: stack_approach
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
    transitions: {failed: grasp_1, succeeded: detect_1, timeout: select_1}
  grasp_1:
    skill: grasp
    params: []
    transitions: {failed: fsa_reach_1, succeeded: nn_move_1}
  detect_1:
    skill: detect
    params: []
    transitions: {failed: detect_1, succeeded: grasp_2}
  select_1:
    skill: select
    params: [0.3559739101012316]
    transitions: {succeeded: nn_move_1}
  nn_move_1:
    skill: nn_move
    params: [0.4754601394740463, 0.49299888945466247, 0.5492740566599221, 0.5031500229264678, 0.4754421439011564,
      0.5444358209079138, 0.4858505919085246, 0.5384768232563582, 0.5456581640068793, 0.49401283182885014,
      0.47435147102415615, 0.46791376796854306, 0.5002492318106116, 0.5498171467839598, 0.5230197348322012,
      0.5150971746921802, 0.5013348356862783, 0.5233430354514763, 0.5064707564628392, 0.486201744186652,
      0.5025817809713437, 0.48693254218592247, 0.5006504111602235, 0.5359510680350608, 0.4556653407619893,
      0.4694388368195383, 0.5354262570340196, 0.4857157808184748, 0.5146144223060101, 0.5116080841428767,
      0.45330115565176554, 0.4957203596903751, 0.5109955217561715, 0.48390112802920854, 0.4616978745299032,
      0.5043660491296373, 0.5446778412195388, 0.4916728399558996, 0.5220412450681814, 0.5276855911078464]
    transitions: {collided: fsa_reach_1, failed: place_1, succeeded: place_2}
  grasp_2:
    skill: grasp
    params: []
    transitions: {failed: place_1, succeeded: grasp_2}
  place_2:
    skill: place
    params: []
    transitions: {failed: select_1, succeeded: succeeded}
provenance: {package_version: 0.1.0, task: stack_approach, seed: 1, world: 'symbolic, calibrated by stack.yaml',
  generation: 180, fitness: 0.008, final: true, stop_reason: stall, confirmed_success_rate: 0.95, confirmed_trials: 100,
  chosen: 'evolved with the defaults after the simulated PR2''s table, held-object and place fixes and the carried-object rule; in-process in Drake on 40 scenarios (seed 7): 38 of 40, as in the symbolic world; the only seed evolved and validated so (seeds 2 to 4 were not run)'}
