"""The ROS 1 layer, the only place that imports rospy: skill servers, the executive, the Jasmine
bridge, evolution status; thin adapters onto the core.

The public part, for a package of one's own: ``serve_skill`` (a spec and a function as a
skill the executive calls, with its contract in ``fsa_evolve.ros.serve``), ``serve_task`` (a
task's skills as they are), ``current_context`` (a task's skill's goal, when served),
``SkillContext``, ``spin``; ``serve_call_skill`` and ``load_call_skill`` (an existing action
or service declared as a skill in YAML, ``fsa_evolve.ros.call_skill``).
"""

from fsa_evolve.ros.call_skill import load_call_skill, serve_call_skill
from fsa_evolve.ros.serve import Preempted, SkillContext, TimedOut, current_context, serve_skill, serve_task, spin

__all__ = ["serve_skill", "SkillContext", "spin", "Preempted", "TimedOut", "serve_task", "current_context",
           "serve_call_skill", "load_call_skill"]
