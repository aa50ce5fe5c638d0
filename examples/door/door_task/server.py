"""The door's skills as ROS skill servers, for the executive: ``python -m door_task.server``.

Each skill of the task is served at ``/skills/<name>`` by ``fsa_evolve.ros.serve_skill``,
acting on one simulated door drawn with ``~seed`` (default 1). On a robot, the functions
would drive it instead; the FSA files do not change.
"""

import numpy as np
import rospy

from fsa_evolve.ros import serve_skill, spin
from door_task.task import SKILLS, DoorWorld


def main() -> None:
    rospy.init_node("door_skills", anonymous=True)
    rng = np.random.default_rng(int(rospy.get_param("~seed", 1)))
    door = DoorWorld.random(rng)
    rospy.loginfo("door_skills: %s", door)

    def served(run):
        return lambda values, blackboard, context: run(values, door, blackboard, rng)

    for skill in SKILLS.skills.values():
        serve_skill(skill.spec, served(skill.run), timeout=5.0)
    spin()


if __name__ == "__main__":
    main()
