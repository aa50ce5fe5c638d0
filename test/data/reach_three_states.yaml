format: fsa_evolve/skill_fsa
version: 1
task: reach
start: detect_1
outcomes: [succeeded, failed]
states:
  detect_1:
    skill: detect
    params: []
    transitions: {failed: detect_1, succeeded: nn_move_1}
  nn_move_1:
    skill: nn_move
    params: [0.5495083942839231, 0.48892792530040374, 0.5047332969594194, 0.6948849766987102, 0.5412406939453703,
      0.3857351836419278, 0.4936234391366949, 0.5241709497554451, 0.48124143789217555, 0.4820514005697769,
      0.6035526869380601, 0.5428762976710282, 0.5557200588077745, 0.4542241568885484, 0.4037649317773993,
      0.5120009612166988, 0.29617728581732117, 0.5892353955425906, 0.43006742383198043, 0.7982903244331373,
      0.49077693054039373, 0.7657177093958643, 0.46868551430896827, 0.5103127527787309, 0.41404200437627414,
      0.5074635363956784, 0.41643326604209757, 0.3763296775961634, 0.4612836759279931, 0.6431604830495677,
      0.5894697930350993, 0.5755680960864793, 0.35781660629160855, 0.3358810237831402, 0.5625839973713151,
      0.535629568363618, 0.41524236493519084, 0.5499798921335466, 0.5592600698736211, 0.5163923888110229]
    transitions: {collided: nn_move_1, failed: push_1, succeeded: push_1}
  push_1:
    skill: push
    params: [0.14400445074435003]
    transitions: {failed: detect_1, succeeded: succeeded}
provenance: {package_version: 0.1.0, task: reach, seed: 5, world: 'symbolic, calibrated by reach.yaml',
  generation: 99, fitness: 0.006, final: true, stop_reason: target, confirmed_success_rate: 0.98, confirmed_trials: 100,
  chosen: 'seeds 1 to 12 evolved, all met the target; seeds 1 to 7 validated in-process in Drake on 50 scenarios (seed 7): seed 1 40, 2 41, 3 35, 4 50, 5 50, 6 40, 7 46 successes; seed 5 chosen, tied with seed 4 and the smaller FSA (3 states against 4)'}
