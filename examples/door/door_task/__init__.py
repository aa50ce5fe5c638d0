"""A task of one's own, written only against ``fsa_evolve.api``: a robot opens a door.

``make_task`` builds it; ``door_task.server`` serves its skills to the executive.
"""

from door_task.task import SKILLS, DoorWorld, make_task, score

__all__ = ["SKILLS", "DoorWorld", "make_task", "score"]
