# The interfaces of a PR2, as the ros backend of skill_server.py drives them (its ~robot
# parameters override any of these). The simulated robot (sim_robot.launch) provides them all.
# Another robot: give its topic, action, frame and joint names here, or remap.
joint_states: /joint_states
arm_command: r_arm_controller/command      # trajectory_msgs/JointTrajectory
arm_joints: [r_shoulder_pan_joint, r_shoulder_lift_joint, r_upper_arm_roll_joint, r_elbow_flex_joint,
             r_forearm_roll_joint, r_wrist_flex_joint, r_wrist_roll_joint]
torso_command: torso_controller/command     # trajectory_msgs/JointTrajectory, sent with the arm's stamp
torso_joint: torso_lift_joint
gripper_command: r_gripper_controller/command  # one-point JointTrajectory: positions [gap m], effort [N]
gripper_joint: r_gripper_joint               # its position in /joint_states: the gap between the fingertips
gripper_effort: 50.0                         # N when closing on an object
detections: detections                       # visualization_msgs/MarkerArray: ns name, text kind, scale size
detection_request: detections/request        # std_msgs/Empty: ask for one array
move_base_action: move_base                  # move_base_msgs/MoveBaseAction
goal_frame: base_link                        # the frame of base goals (a motion relative to the robot)
base_frame: base_footprint                   # the frame skills plan in: the floor under the base
odom_frame: odom
goal_tolerance: 0.05       # rad: every joint this close to a trajectory's last point ...
still_velocity: 0.02       # rad/s: ... and slower than this: reached
stall_time: 1.0            # s that slow elsewhere: stalled
time_factor: 3.0           # a trajectory has this many times its duration (plus 5 s) to arrive
grip_settle: 0.3           # s without the gap changing: the grip has ended
grip_timeout: 10.0         # s at most for a grip
state_timeout: 2.0         # s without /joint_states: the robot is gone (the skill aborts)
detection_timeout: 2.0     # s to wait for detections after a request: then a miss
move_base_timeout: 60.0    # s for a base goal
collided_min_motion: 0.01  # m toward an aborted goal that mean the base met something on the way
