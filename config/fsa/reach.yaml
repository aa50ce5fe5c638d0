format: fsa_evolve/skill_fsa
version: 1
task: reach
start: nn_move_1
outcomes: [succeeded, failed]
states:
  nn_move_1:
    skill: nn_move
    params: [0.479674319772823, 0.3186792367938173, 0.6231767559355657, 0.5284354348378755, 0.5754035186945927,
      0.45854920856988685, 0.6010946311623816, 0.7295144109939257, 0.3311367075051804, 0.46877397957121636,
      0.4813505825098172, 0.5225788361372434, 0.6391817845212122, 0.5517348130801627, 0.4633920582282235,
      0.40562335954275935, 0.3995396536817307, 0.26724941643243644, 0.49804644183106694, 0.38217790261236106,
      0.5218793240979595, 0.5160534330213933, 0.450461029556774, 0.4551279142596707, 0.5959622001413928,
      0.492658638582149, 0.45311255589349103, 0.5843587338581989, 0.5699915424235774, 0.6591622484096723,
      0.593642054766053, 0.5578664570062426, 0.4230053262285247, 0.4099128910157294, 0.273580625757117,
      0.5962079541526388, 0.6784615534517457, 0.566220329764955, 0.4531246186802126, 0.46893970323166206]
    transitions: {collided: push_1, failed: detect_1, succeeded: push_1}
  push_1:
    skill: push
    params: [0.48957217880715775]
    transitions: {failed: detect_1, succeeded: succeeded}
  detect_1:
    skill: detect
    params: []
    transitions: {failed: nn_move_1, succeeded: nn_move_1}
provenance: {package_version: 0.1.0, task: reach, seed: 1, world: 'symbolic, calibrated by reach.yaml',
  generation: 107, fitness: 0.006, final: true, stop_reason: target, confirmed_success_rate: 0.99, confirmed_trials: 100,
  chosen: 'the only run: seed 1 with the task defaults, not chosen among several; its stop test passed 2912 of 3000 fresh scenarios'}
