format: fsa_evolve/skill_fsa
version: 1
task: door_task:make_task
start: turn_handle_1
outcomes: [succeeded, failed]
states:
  turn_handle_1:
    skill: turn_handle
    params: [0.8812786552275449]
    transitions: {latched: find_handle_1, slipped: find_handle_1, unlatched: grasp_handle_1}
  find_handle_1:
    skill: find_handle
    params: []
    transitions: {found: grasp_handle_2, not_found: grasp_handle_1}
  grasp_handle_1:
    skill: grasp_handle
    params: [0.8939283708294048]
    transitions: {holding: pull_1, missed: find_handle_1}
  grasp_handle_2:
    skill: grasp_handle
    params: [0.6295657190473319]
    transitions: {holding: turn_handle_1, missed: grasp_handle_2}
  pull_1:
    skill: pull
    params: [0.8051263177366894]
    transitions: {opened: succeeded, stuck: grasp_handle_2}
provenance: {package_version: 0.1.0, task: 'door_task:make_task', seed: 1, generation: 18, fitness: 0.01,
  final: true, stop_reason: target, confirmed_success_rate: 1.0, confirmed_trials: 100}
