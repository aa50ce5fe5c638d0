format: fsa_evolve/skill_fsa
version: 1
task: reach
start: push_1
outcomes: [succeeded, failed]
states:
  push_1:
    skill: push
    params: [0.3310347027195713]
    transitions: {failed: detect_1, succeeded: succeeded}
  detect_1:
    skill: detect
    params: []
    transitions: {failed: detect_1, succeeded: nn_move_1}
  nn_move_1:
    skill: nn_move
    params: [0.5236239310348888, 0.6108777442547048, 0.5381947294476012, 0.6153668279488891, 0.5873881762041098,
      0.4003534564067405, 0.6735162115719624, 0.39404379639967235, 0.31966609434134635, 0.37485321027254526,
      0.4335722468798409, 0.49337489247720323, 0.3675546927487752, 0.46675882421244097, 0.5221367756390524,
      0.367822251797369, 0.408813935053286, 0.6030602882704128, 0.36653437209245165, 0.5042853229887784,
      0.5843667356563359, 0.49342796075157186, 0.5360817472065077, 0.5139974544073176, 0.34331079883122956,
      0.559057537896477, 0.31971399163772174, 0.45049652542900803, 0.428928364741697, 0.6812318191802105,
      0.42623930233017565, 0.591288263519976, 0.49364819028685314, 0.39627569818227226, 0.6434960980594117,
      0.5715976650709687, 0.4188049947361278, 0.5450336407998225, 0.6003411882895411, 0.49326860691907937]
    transitions: {collided: push_1, failed: nn_move_1, succeeded: push_1}
provenance: {package_version: 0.1.0, task: reach, seed: 5, world: 'symbolic, calibrated by reach.yaml',
  generation: 177, fitness: 0.006, final: true, stop_reason: target, confirmed_success_rate: 0.97, confirmed_trials: 100,
  chosen: 'seeds 1 to 6 evolved, 3 met the target; of those the best on 395 fresh symbolic scenarios (seed 1):
    seed 5 92.7 %, seed 1 92.4 %, seed 6 90.4 %'}
