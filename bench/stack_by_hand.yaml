# A stacking FSA written by hand, not evolved: the ceiling of the 'stack_approach' task's skills.
# Look at the small object, drive so it stands 0.60 m ahead and 0.15 m right, look again,
# grasp (on a miss start over); look at the large one, drive so it stands 0.40 m ahead and
# 0.15 m right (nearer than the hand, so what it carries does not cross the large one), look
# again, place (on a miss look and drive again). Each approach retries an aborted motion.
#   fsa-evolve evaluate bench/stack_by_hand.yaml --trials 395
format: fsa_evolve/skill_fsa
version: 1
task: stack_approach
start: detect_s
outcomes:
- succeeded
- failed
states:
  detect_s:
    skill: detect
    params: []
    transitions:
      succeeded: approach_s
      failed: detect_s
  approach_s:
    skill: approach
    params:
    - 0.4285714285714286
    - 0.46428571428571436
    transitions:
      succeeded: detect_g
      collided: detect_g
      failed: approach_s
  detect_g:
    skill: detect
    params: []
    transitions:
      succeeded: grasp
      failed: detect_g
  grasp:
    skill: grasp
    params: []
    transitions:
      succeeded: detect_l
      failed: detect_s
  detect_l:
    skill: detect
    params: []
    transitions:
      succeeded: approach_l
      failed: detect_l
  approach_l:
    skill: approach
    params:
    - 0.14285714285714285
    - 0.46428571428571436
    transitions:
      succeeded: detect_p
      collided: detect_p
      failed: approach_l
  detect_p:
    skill: detect
    params: []
    transitions:
      succeeded: place
      failed: detect_p
  place:
    skill: place
    params: []
    transitions:
      succeeded: succeeded
      failed: detect_l
