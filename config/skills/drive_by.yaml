# A base motion as a skill: a goal to move_base (the PR2's and the simulated PR2's), relative
# to where the base stands. Serve it with: rosrun fsa_evolve call_skills.py drive_by.yaml
format: fsa_evolve/call_skill
version: 1
skill: drive_by
doc: Drive the base by (dx, dy) in its own frame with move_base; blocked when move_base gives up.
action: move_base_msgs/MoveBase
server: /move_base
timeout: 60
params:
  - {name: dx, lo: -0.3, hi: 0.3, unit: m, field: target_pose.pose.position.x}
  - {name: dy, lo: -0.3, hi: 0.3, unit: m, field: target_pose.pose.position.y}
goal:
  target_pose.header.frame_id: base_link
  target_pose.pose.orientation.w: 1.0
outcomes:
  - {state: succeeded, outcome: moved}
  - {otherwise: blocked}
write:
  drive_by: $state
