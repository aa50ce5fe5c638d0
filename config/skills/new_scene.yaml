# A service as a skill: the simulated PR2's reset (fsa_evolve/ResetWorld) draws validation's
# scenario 'trial' of 'seed'; the scenario's description goes on the blackboard.
format: fsa_evolve/call_skill
version: 1
skill: new_scene
doc: Start the simulated world afresh with validation's scenario 'trial' of seed 1.
service: fsa_evolve/ResetWorld
server: /sim_robot/reset
params:
  - {name: trial, lo: 0, hi: 99, field: trial}
goal:
  seed: 1
outcomes:
  - {state: succeeded, outcome: done}
  - {otherwise: failed}
write:
  scene: scenario
