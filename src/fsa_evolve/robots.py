"""A robot's interface parameters: ``config/robots/pr2.yaml`` (topic, action, frame and joint
names; the tolerances by which a skill judges what the robot reports), with a user's values
on top. The ROS robot (``fsa_evolve.ros.robot``) and the in-process one
(``fsa_evolve.drake.robot_skills.DirectRobot``) judge by the same numbers."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from fsa_evolve.errors import InputError
from fsa_evolve.paths import config_dir

DEFAULTS: dict[str, Any] = {}  # filled from config/robots/pr2.yaml on first use


def robot_params(given: dict | None = None, source: str = "~robot") -> dict[str, Any]:
    """``config/robots/pr2.yaml`` with ``given`` on top; an unknown key is an error."""
    if not DEFAULTS:
        path = Path(config_dir()) / "robots" / "pr2.yaml"
        DEFAULTS.update(yaml.safe_load(path.read_text()))
    given = dict(given or {})
    unknown = sorted(set(given) - set(DEFAULTS))
    if unknown:
        raise InputError(source, f"no robot parameter {unknown[0]!r}; they are {', '.join(sorted(DEFAULTS))}")
    return {**DEFAULTS, **given}
