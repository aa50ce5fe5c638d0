"""The manipulation world of the PR2 tasks: a base in front of a table, objects on it, one gripper.

The skills (detect, move_base, approach, nn_move, check_reachable, push, grasp, place, open_gripper,
select) are written once, against a small physics interface that two worlds implement:

- ``SymbolicWorld`` (here, pure Python): the fast simulator the GA evolves in. Which object
  positions the arm can push or grasp comes from the Drake-built reachability map;
  actions fail with configurable probabilities; base motion is noisy; the base stops at the
  table's edge and reports a collision.
- ``fsa_evolve.drake.world.DrakeWorld``: the same interface, acted out in Drake (IK on the
  robot model, contact simulation of pushes and grasps, base collision geometry).

An FSA file therefore runs unchanged on either backend. The frame of the world is the
table's: its near edge runs along ``x = TABLE_X``, the robot keeps facing it (the base moves
holonomically and never turns; the map and the Drake scenes assume a table square to it).

What the robot knows lives on the blackboard: ``detect`` writes noisy estimates of the
objects in the robot's frame, and base motions update them by dead reckoning (by the
motion commanded, not the one that happened), so estimates go stale and a good FSA
re-detects. The physics acts on the true poses.

The package holds the world (``world``: state, rules, the symbolic physics), the recurrent
net of ``nn_move`` (``net``) and the skills (``skills``); the names below are what tasks and
the Drake layer use.
"""

from fsa_evolve.tasks.manipulation.net import NN_HIDDEN, NN_INIT, NN_INPUTS, NN_ITERATIONS, NN_MOTION, \
    NN_OUTPUTS, NN_PARAMS, NN_RANGE, NN_UNITS, NN_WEIGHT_RANGE, NN_WEIGHTS, nn_outputs, nn_step
from fsa_evolve.tasks.manipulation.skills import RUN, SKILLS, SPECS, library
from fsa_evolve.tasks.manipulation.world import AIM_TOLERANCE, BAG_WALL, BASE_CLEARANCE, CARRY_CLEARANCE, CARRY_MARGIN, \
    GRASP_APPROACH, GRIP_DEPTH, GRIPPER_MAX, KINDS, PUSH_BACKOFF, TABLE_DEPTH, TABLE_HALF_WIDTH, TABLE_HEIGHT, \
    TABLE_X, CalibratedWorld, Physics, Scenario, SymbolicWorld, Thing, WorldConfig, WorldFactory, WorldState, box, \
    carry_height, grip_height, release_height
