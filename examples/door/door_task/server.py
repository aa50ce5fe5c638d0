"""The door's skills as ROS skill servers, for the executive: ``python -m door_task.server``.

``fsa_evolve.ros.serve_task`` serves each skill of the task as it is, at ``/skills/<name>``,
acting on one simulated door drawn with ``~seed`` (default 1). On a robot, the skills would
drive it instead (a long one calls ``current_context().check()`` to stop when the executive
cancels it); the FSA files do not change.
"""

import rospy

from fsa_evolve.ros import serve_task, spin
from door_task.task import make_task


def main() -> None:
    rospy.init_node("door_skills", anonymous=True)
    served = serve_task(make_task(), seed=int(rospy.get_param("~seed", 1)), timeout=5.0)
    rospy.loginfo("door_skills: serving %s", ", ".join(served))
    spin()


if __name__ == "__main__":
    main()
