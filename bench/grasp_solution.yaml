format: fsa_evolve/skill_fsa
version: 1
task: grasp
start: detect_1
outcomes: [succeeded, failed]
states:
  detect_1:
    skill: detect
    params: []
    transitions: {succeeded: move_gripper_1, failed: detect_1}
  move_gripper_1:
    skill: move_gripper
    params: [0.8]
    transitions: {succeeded: check_aligned_1, failed: move_gripper_1}
  check_aligned_1:
    skill: check_aligned
    params: [0.15]
    transitions: {aligned: grasp_1, misaligned: move_gripper_1}
  grasp_1:
    skill: grasp
    params: [0.6]
    transitions: {succeeded: check_grasp_1, failed: detect_1}
  check_grasp_1:
    skill: check_grasp
    params: []
    transitions: {holding: succeeded, empty: detect_1}
