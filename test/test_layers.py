"""The parts of the package and what each may import (docs/design.md draws them): every
import statement of every module, at the top or inside a function, is held to the rules."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from conftest import ROOT

PACKAGE = ROOT / "src" / "fsa_evolve"
SHARED = {"fsa_evolve", "fsa_evolve.errors", "fsa_evolve.atomic", "fsa_evolve.inputs", "fsa_evolve.streams",
          "fsa_evolve.executors", "fsa_evolve.figures", "fsa_evolve.paths", "fsa_evolve.progress"}
COMMAND_LINE = {"fsa_evolve.cli", "fsa_evolve.__main__"}  # assembles both parts and the Drake and ROS layers
MIDDLEWARE = ("rospy", "rosgraph", "actionlib", "tf2_ros", "pydrake")


def part(module: str) -> str:
    if module in SHARED:
        return "shared"
    if module in COMMAND_LINE:
        return "command line"
    for name in ("swarm", "drake", "ros"):
        if module == f"fsa_evolve.{name}" or module.startswith(f"fsa_evolve.{name}."):
            return name
    return "core"


# What each part may import of the package's parts, and which middleware.
ALLOWED = {
    "shared": ({"shared"}, ()),
    "core": ({"shared", "core"}, ()),
    "swarm": ({"shared", "swarm"}, ()),
    "drake": ({"shared", "core", "drake"}, ("pydrake",)),
    "ros": ({"shared", "core", "swarm", "drake", "ros"}, ("rospy", "rosgraph", "actionlib", "tf2_ros")),
    "command line": ({"shared", "core", "swarm", "drake", "ros", "command line"}, ()),
}


def modules() -> list[tuple[str, Path]]:
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        found.append((name, path))
    return found


def imports(path: Path, module: str) -> set[str]:
    names = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            names |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom):
            if node.level:  # relative: resolve against the module's package
                base = module.split(".")[: len(module.split(".")) - node.level + (path.name == "__init__.py")]
                names.add(".".join(base + ([node.module] if node.module else [])))
            elif node.module:
                names.add(node.module)
                if node.module == "fsa_evolve":  # from fsa_evolve import swarm
                    names |= {f"fsa_evolve.{alias.name}" for alias in node.names
                              if (PACKAGE / alias.name).is_dir() or (PACKAGE / f"{alias.name}.py").is_file()}
    return names


@pytest.mark.parametrize("module, path", modules(), ids=[m for m, _ in modules()])
def test_each_module_imports_only_what_its_part_may(module: str, path: Path) -> None:
    mine = part(module)
    parts, middleware = ALLOWED[mine]
    wrong = []
    for name in sorted(imports(path, module)):
        top = name.split(".")[0]
        if top == "fsa_evolve":
            if name.startswith("fsa_evolve.msg") or name.startswith("fsa_evolve.srv"):
                target = "ros"  # the generated messages belong to the ROS layer
            else:
                target = part(name)
            if target not in parts:
                wrong.append(f"{name} ({target})")
        elif top in MIDDLEWARE and top not in middleware:
            wrong.append(name)
    assert wrong == [], f"{module} ({mine}) imports {', '.join(wrong)}"


def test_the_rules_have_teeth() -> None:
    """The parts the rules name exist, and each holds modules."""
    seen = {part(m) for m, _ in modules()}
    assert seen == set(ALLOWED)
    assert part("fsa_evolve.swarm.phenome") == "swarm" and part("fsa_evolve.runtime") == "core"


def test_no_two_swarm_modules_import_each_other() -> None:
    graph = {m: {n for n in imports(p, m) if n.startswith("fsa_evolve.swarm.")} for m, p in modules()
             if m.startswith("fsa_evolve.swarm.")}
    cycles = sorted(f"{a} <-> {b}" for a in graph for b in graph[a] if a in graph.get(b, ()) and a < b)
    assert cycles == []


def test_every_module_says_what_it_is() -> None:
    bare = [m for m, path in modules() if not ast.get_docstring(ast.parse(path.read_text()))]
    assert bare == []
