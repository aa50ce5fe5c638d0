"""Where the package's data lives: ``config/`` (task settings, the shipped FSAs, the swarm's start
automaton), ``launch/``, ``urdf/`` (the PR2 model: Drake's and ``/robot_description``) and
``rviz/``, in the source tree or in a catkin install space.

In a source checkout they sit beside ``src/``; ``catkin_make install`` puts them in
``<prefix>/share/fsa_evolve`` beside ``<prefix>/lib/python3/dist-packages/fsa_evolve``; otherwise
the package is looked up on ``ROS_PACKAGE_PATH``, as ``rospack find`` would. Data inside the
Python package (the reachability map, the live view's page) is found beside the modules.
"""

from __future__ import annotations

import functools
import os
from pathlib import Path

NAME = "fsa_evolve"


def slug(name: str) -> str:
    """``name`` as a file name: a task path ``package.module:factory`` becomes ``package_module_factory``."""
    return "".join(c if c.isalnum() or c in "_-" else "_" for c in name)


def _is_package(path: Path) -> bool:
    return (path / "package.xml").is_file() and (path / "config").is_dir()


@functools.lru_cache(maxsize=1)
def package_dir() -> Path:
    """The folder holding ``package.xml``, ``config/`` and ``launch/``; when none is found, the
    checkout's place, so that reading a file there names the path that is missing."""
    here = Path(__file__).resolve().parent
    candidates = [here.parents[1]]  # src/fsa_evolve -> the checkout
    candidates += [prefix / "share" / NAME for prefix in here.parents[3:4]]  # <prefix>/lib/python3/dist-packages
    for entry in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep):
        if entry:
            candidates += [Path(entry) / NAME, Path(entry)]
    for candidate in candidates:
        if _is_package(candidate):
            return candidate
    return candidates[0]


def pr2_model() -> Path:
    """The PR2 model: Drake's (``fsa_evolve.drake.pr2``) and, capsules drawn as cylinders,
    ``/robot_description`` (``fsa_evolve.ros.description``)."""
    return package_dir() / "urdf" / "pr2.urdf"


def config_dir(*parts: str) -> Path:
    """``config/`` of the package, or a path inside it."""
    return package_dir().joinpath("config", *parts)
