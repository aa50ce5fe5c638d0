"""``/robot_description`` for robot_state_publisher and RViz: the PR2 model the simulation uses
(``urdf/pr2.urdf``), with each capsule drawn as a cylinder of the same radius and length
(ROS's URDF parser knows no capsules; Drake's does). ``rosrun fsa_evolve robot_description.py``
prints it, as ``sim_robot.launch`` loads it."""

from __future__ import annotations

import re
import sys
from pathlib import Path

from fsa_evolve.paths import pr2_model


def robot_description(path: str | Path | None = None) -> str:
    """The model at ``path`` (default the simulated PR2's) as ROS's URDF parser reads it."""
    text = Path(path or pr2_model()).read_text(encoding="utf-8")
    return re.sub(r"<capsule\b", "<cylinder", text)


def main() -> int:
    sys.stdout.write(robot_description())
    return 0
