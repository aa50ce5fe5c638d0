"""``fsa-evolve new-task NAME [DIR]``: the start of a task package of one's own.

It writes a catkin package ``NAME`` (in ``DIR``, default ``./NAME``) from the templates in
``fsa_evolve/data/new_task`` (every ``@name@`` in a file or path becomes ``NAME``): a task
module written against ``fsa_evolve.api`` (a light switch to find and press), a skill server
(``fsa_evolve.ros.serve_task``), an FSA file of the task, a launch file that runs it on the
executive, and a test that evolves the task and runs the file. The package is written into a
temporary folder beside ``DIR`` and renamed into place, so a failed command leaves nothing
half written, and an existing ``DIR`` that is not empty is never touched.
"""

from __future__ import annotations

import keyword
import os
import re
import shutil
import tempfile
from pathlib import Path

from fsa_evolve.errors import InputError

TEMPLATES = Path(__file__).resolve().parent / "data" / "new_task"
SUFFIX = ".tmpl"
PLACEHOLDER = "@name@"
NAME = re.compile(r"[a-z][a-z0-9_]*\Z")  # a ROS package name (REP 144) that is also a Python module's


def check_name(name: str) -> str:
    """``name`` if it can name both the catkin package and its Python module, else InputError."""
    if not NAME.match(name) or keyword.iskeyword(name):
        raise InputError("new-task", f"{name!r} is not a package name (lowercase letters, digits and _, "
                                     "starting with a letter; not a Python keyword)")
    if name in ("fsa_evolve", "test", "rospy") or name.startswith("fsa_evolve_"):
        raise InputError("new-task", f"{name!r} would hide a module of the same name; choose another")
    return name


def templates() -> list[Path]:
    """The template files, relative to ``TEMPLATES``, in a fixed order."""
    return sorted(p.relative_to(TEMPLATES) for p in TEMPLATES.rglob("*" + SUFFIX))


def new_task(name: str, directory: str | Path | None = None) -> list[Path]:
    """Write the package ``name`` into ``directory`` (default ``./name``, which must not exist
    or be empty); the files written, relative to it."""
    check_name(name)
    target = Path(directory if directory is not None else name)
    if target.exists() and (not target.is_dir() or any(target.iterdir())):
        raise InputError(str(target), "exists and is not an empty folder; new-task writes a new package only")
    target.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{name}-", dir=target.parent))
    written = []
    try:
        for template in templates():
            relative = Path(str(template)[:-len(SUFFIX)].replace(PLACEHOLDER, name))
            path = staging / relative
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text((TEMPLATES / template).read_text().replace(PLACEHOLDER, name))
            if path.parent.name == "scripts":
                path.chmod(0o755)
            written.append(relative)
        staging.chmod(0o755)  # mkdtemp's 0700 is no package's mode
        if target.exists():
            target.rmdir()  # empty: checked above
        os.rename(staging, target)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    return written
