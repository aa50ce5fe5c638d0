"""What a command loads: the light commands start without the heavy libraries (numba, Drake,
ROS, matplotlib, networkx, Dask), each of which a command loads when it uses it; the swarm
package's public names load their modules on first use and are the modules' own objects."""

from __future__ import annotations

import subprocess
import sys

import pytest

from conftest import ROOT

HEAVY = ("numba", "pydrake", "rospy", "matplotlib", "networkx", "dask", "scipy")

PROBE = """
import contextlib, io, json, sys
from fsa_evolve.cli import main
with contextlib.redirect_stdout(io.StringIO()):
    try:
        code = main({argv!r})
    except SystemExit as exc:
        code = exc.code
print(json.dumps([code, sorted(m for m in {heavy!r} if m in sys.modules)]))
"""


def loaded(*argv: str) -> tuple[int, list[str]]:
    """The exit status of ``fsa-evolve ARGV`` run in a fresh interpreter, and the heavy
    libraries it had loaded when it returned."""
    import json

    done = subprocess.run([sys.executable, "-c", PROBE.format(argv=list(argv), heavy=HEAVY)], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    code, modules = json.loads(done.stdout.strip().splitlines()[-1])
    return code, modules


@pytest.mark.parametrize("argv", [("--help",), ("tasks",), ("show", "config/fsa/stack.yaml"),
                                  ("phenome", "decode", "config/swarm/collision_avoidance.yaml"),
                                  ("swarm", "--help")])
def test_a_light_command_loads_no_heavy_library(argv: tuple[str, ...]) -> None:
    code, modules = loaded(*argv)
    assert code == 0 and modules == [], (argv, code, modules)


def test_a_command_loads_the_library_it_uses(tmp_path) -> None:
    """The probe sees what a command loads: an evaluation of the reach FSA steps its net, a
    swarm run meets robots (both numba), and neither loads Drake or ROS."""
    code, modules = loaded("evaluate", "config/fsa/reach.yaml", "--trials", "2")
    assert code == 0 and "numba" in modules and "pydrake" not in modules and "rospy" not in modules
    code, modules = loaded("swarm", "--robots", "4", "--minutes", "0.5", "--runs", "1", "--out", str(tmp_path / "s"))
    assert code == 0 and "numba" in modules and "pydrake" not in modules and "rospy" not in modules


def test_the_swarm_packages_public_names_are_its_modules_objects() -> None:
    import importlib

    import fsa_evolve.swarm as swarm

    for name in swarm.__all__:
        home = importlib.import_module(f"fsa_evolve.swarm.{swarm._HOME[name]}")
        assert getattr(swarm, name) is getattr(home, name), name
    assert set(swarm.__all__) <= set(dir(swarm))
    with pytest.raises(AttributeError, match="no attribute 'nothing'"):
        getattr(swarm, "nothing")
