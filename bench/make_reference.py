"""Make docs/api.md, docs/config.md and config/<task>.yaml from the code: the public API's
docstrings, the evolution settings' own metadata and each built-in task's settings.

    python bench/make_reference.py [--check]

``--check`` compares instead of writing and exits 1 when a file is stale; either way a name
of the public API without a docstring (``#:`` comment, for a constant or a type alias) is an
error (exit 2). The test suite runs the check.
"""

from __future__ import annotations

import argparse
import ast
import dataclasses
import functools
import importlib
import inspect
import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
CONFIG = ROOT / "config"
MODULES = {
    "fsa_evolve.api": "What a package of one's own imports to declare skills, build a task, and evolve, "
                      "evaluate, draw and run FSAs of it.",
    "fsa_evolve.ros": "Serving skills to the executive from a ROS node of one's own.",
}
KINDS = {"int": "integer", "bool": "true or false", "prob": "probability, 0 to 1", "nonneg": "number, 0 or more",
         "number": "number", "choice": "name"}


@functools.cache
def _comments(module: Any) -> dict[str, str]:
    """``#:`` comments on the lines just above a module-level assignment, by the name assigned
    (each module read and parsed once)."""
    found: dict[str, str] = {}
    source = Path(inspect.getsourcefile(module) or "").read_text()
    lines = source.splitlines()
    for node in ast.parse(source).body:
        targets = node.targets if isinstance(node, ast.Assign) else [node.target] if isinstance(node, ast.AnnAssign) \
            else []
        names = [t.id for t in targets if isinstance(t, ast.Name)]
        text, row = [], node.lineno - 2
        while row >= 0 and lines[row].lstrip().startswith("#:"):
            text.insert(0, lines[row].lstrip()[2:].strip())
            row -= 1
        for name in names:
            if text:
                found[name] = " ".join(text)
    return found


def _doc(module: Any, name: str, obj: Any) -> str:
    """The docstring a reader gets for ``name``: its own, or the ``#:`` comment where it is defined."""
    if inspect.isclass(obj) or inspect.isfunction(obj) or inspect.ismethod(obj):
        return inspect.getdoc(obj) or ""
    ours = [m for m in list(sys.modules.values()) if m is not None and m.__name__.startswith("fsa_evolve")
            and (getattr(m, "__file__", "") or "").endswith(".py")]
    for source in (module, *ours):
        if getattr(source, name, None) is obj:
            doc = _comments(source).get(name)
            if doc:
                return doc
    return ""


def _signature(obj: Any) -> str:
    try:
        return str(inspect.signature(obj))
    except (TypeError, ValueError):
        return ""


def _methods(cls: type) -> list[tuple[str, str, str]]:
    rows = []
    for name, member in cls.__dict__.items():
        if name.startswith("_"):
            continue
        fn = member.fget if isinstance(member, property) else getattr(member, "__func__", member)
        if not (inspect.isfunction(fn) or isinstance(member, property)):
            continue
        summary = (inspect.getdoc(fn) or "").split("\n\n")[0].replace("\n", " ")
        rows.append((name, "" if isinstance(member, property) else _signature(fn), summary))
    return rows


def api_reference() -> tuple[str, list[str]]:
    """docs/api.md, and the exported names that have no documentation."""
    out = ["# API reference", "",
           "Made by `python bench/make_reference.py` from the docstrings; a test keeps it current. These are "
           "the names a package of one's own imports; they change only as [CHANGELOG.md](../CHANGELOG.md) says.",
           ""]
    missing = []
    for module_name, summary in MODULES.items():
        module = importlib.import_module(module_name)
        out += [f"## `{module_name}`", "", summary, ""]
        for name in module.__all__:
            obj = getattr(module, name)
            doc = _doc(module, name, obj)
            if not doc:
                missing.append(f"{module_name}.{name}")
            if inspect.isclass(obj):
                kind = "exception" if issubclass(obj, BaseException) else "class"
                out += [f"### `{name}{_signature(obj) if kind == 'class' else ''}`", "", f"*{kind}*", ""]
            elif inspect.isfunction(obj):
                out += [f"### `{name}{_signature(obj)}`", "", "*function*", ""]
            else:
                out += [f"### `{name}`", "", f"*{'constant' if isinstance(obj, (str, int, tuple)) else 'type'}*"
                        + (f" = `{obj!r}`" if isinstance(obj, (str, int, tuple)) else ""), ""]
            out += [doc, ""] if doc else []
            if inspect.isclass(obj) and not issubclass(obj, BaseException):
                methods = _methods(obj)
                if methods:
                    out += ["| member | what it does |", "|:--|:--|"]
                    out += [f"| `{m}{sig}` | {text} |" for m, sig, text in methods]
                    out += [""]
    return "\n".join(out).rstrip() + "\n", missing


def config_reference() -> str:
    from fsa_evolve import operators
    from fsa_evolve.config import FIELDS

    out = ["# Configuration reference", "",
           "Made by `python bench/make_reference.py` from the settings' own metadata "
           "(`fsa_evolve.config.EvolutionConfig`); a test keeps it current.", "",
           "An evolution's settings come, each over the one before, from these defaults, the task's own "
           "(`Task.defaults`; `fsa-evolve tasks` lists the tasks), a YAML file of these keys "
           "(`fsa-evolve evolve --config FILE`; `args:=\"--config FILE\"` of `evolve.launch`) or a mapping "
           "(`config=` of `fsa_evolve.api.evolve`), and the flags `--generations`, `--population` and "
           "`--trials`. Every key "
           "and value is checked before anything runs: an unknown key, a value of the wrong kind or out of "
           "its range is a one-line error naming the file and the key. A run directory's `run.json` records "
           "the settings it ran with.", "",
           "| key | default | kind | what it does |", "|:--|:--|:--|:--|"]
    for name, field in FIELDS.items():
        meta = field.metadata
        kind = KINDS[meta["kind"]]
        if meta["kind"] == "choice":
            kind = f"name: {', '.join(f'`{c}`' for c in getattr(operators, meta['choices']))}"
        bounds = [f"at least {meta['minimum']}" if meta["minimum"] is not None else "",
                  f"at most {meta['maximum']:,}" if meta["maximum"] is not None else ""]
        bounds = [b for b in bounds if b]
        if bounds:
            kind += f" ({', '.join(bounds)})"
        if meta["optional"]:
            kind += "; or none (`null`: off)"
        default = field.default if field.default is not dataclasses.MISSING else ""
        shown = "none" if default is None else str(default).lower() if isinstance(default, bool) else f"{default}"
        out.append(f"| `{name}` | {shown} | {kind} | {meta['doc']} |")
    out += ["", "## What each built-in task sets differently", "",
            "Every other key has its default above. `config/<task>.yaml` writes a task's settings out in full "
            "(made by `python bench/make_reference.py`, as this page is): a start for a `--config` file of one's own.", "",
            "| task | its own settings |", "|:--|:--|"]
    for task in BUILT_IN_TASKS:
        own = ", ".join(f"`{key}: {_yaml_value(value)}`" for key, value in _task_settings(task).items())
        out.append(f"| `{task}` | {own} |")
    out += ["", "Constraints between keys: `elitism` below `population`; `initial_states` at most `max_states`; "
                "with `islands` above 1, at least `elitism + 2` genomes per island and no `restart_after` (two "
                "ways out of a stall: choose one).", "",
            "Names of one's own for `mutation`, `crossover` and `selection` come from "
            "`fsa_evolve.api.register_mutation` and its siblings ([api.md](api.md))."]
    return "\n".join(out) + "\n"


BUILT_IN_TASKS = ("grasp", "reach", "move_to_grasp", "stack", "stack_flat", "stack_approach", "stack_approach_flat")


def _yaml_value(value: Any) -> str:
    import yaml

    return yaml.safe_dump(value, default_flow_style=True).strip().removesuffix("...").strip()


def _task_settings(name: str) -> dict[str, Any]:
    """The settings task ``name`` evolves with that differ from the shared defaults."""
    from fsa_evolve.config import EvolutionConfig, make_config
    from fsa_evolve.tasks import get_task

    task = get_task(name)
    shared = EvolutionConfig().to_dict()
    return {key: value for key, value in make_config(task.defaults, source=name).to_dict().items()
            if value != shared[key]}


def task_config_file(name: str) -> str:
    """``config/<name>.yaml``: every setting task ``name`` evolves with by default."""
    from fsa_evolve.config import EvolutionConfig, make_config
    from fsa_evolve.tasks import get_task

    config = make_config(get_task(name).defaults, source=name).to_dict()
    shared = EvolutionConfig().to_dict()
    lines = [f"# The settings task '{name}' evolves with by default, written out by python bench/make_reference.py",
             "# (the shared defaults of fsa_evolve.config and the task's own, marked). Copy it, change what you",
             f"# want and pass it: fsa-evolve evolve --task {name} --config FILE. docs/config.md says what each does."]
    for key, value in config.items():
        text = f"{key}: {_yaml_value(value)}"
        if value != shared[key]:
            text = f"{text:<28}# the task's own; shared default {_yaml_value(shared[key])}"
        lines.append(text)
    return "\n".join(lines) + "\n"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="compare instead of writing; exit 1 when stale")
    args = parser.parse_args()
    api, missing = api_reference()
    if missing:
        print(f"make_reference: error: no documentation for {', '.join(missing)}", file=sys.stderr)
        return 2
    made = {DOCS / "api.md": api, DOCS / "config.md": config_reference(),
            **{CONFIG / f"{task}.yaml": task_config_file(task) for task in BUILT_IN_TASKS}}
    stale = [path for path, text in made.items() if not path.is_file() or path.read_text() != text]
    if args.check:
        for path in stale:
            print(f"{path.relative_to(ROOT)} is stale: run python bench/make_reference.py")
        return 1 if stale else 0
    for path, text in made.items():
        path.write_text(text)
        print(f"wrote {path.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
