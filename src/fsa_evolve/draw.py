"""Drawing FSAs: Graphviz DOT text, rendered to PNG or SVG by Graphviz's ``dot``."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path
from typing import Mapping

from fsa_evolve.atomic import write_atomic
from fsa_evolve.errors import FsaEvolveError
from fsa_evolve.fsa import SkillFsa
from fsa_evolve.skills import SkillSpec

_OUTCOME_COLOURS = {"succeeded": "#2e7d32", "failed": "#c62828"}


def _quote(text: str) -> str:
    escaped = text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
    return '"' + escaped + '"'


def describe_params(params: tuple[float, ...], spec: SkillSpec | None, *, limit: int = 6) -> list[str]:
    """``name = value unit`` lines for a state's parameters, mapped to the skill's ranges."""
    if spec is None:
        return [f"p{i} = {p:.3f}" for i, p in enumerate(params[:limit])]
    lines = [f"{ps.name} = {ps.value(p):.3g}{(' ' + ps.unit) if ps.unit else ''}"
             for ps, p in zip(spec.params[:limit], params)]
    if len(params) > limit:
        lines.append(f"... {len(params) - limit} more")
    return lines


def node_id(name: str) -> str:
    """The SVG element id of a state (``@outcome`` for a machine outcome) in ``to_dot(ids=True)``."""
    return "state:" + name


def edge_id(state: str, node: str) -> str:
    """The SVG element id of the arrow from ``state`` to ``node`` (a state or ``@outcome``)."""
    return f"edge:{state}->{node}"


def to_dot(fsa: SkillFsa, specs: Mapping[str, SkillSpec], *, title: str = "", ids: bool = False) -> str:
    """DOT text of the FSA; with ``ids``, every state, outcome and arrow carries the SVG id of
    ``node_id``/``edge_id`` (the live viewer highlights them)."""

    def named(kind_id: str) -> str:
        return f", id={_quote(kind_id)}, class={_quote(kind_id.split(':', 1)[0])}" if ids else ""

    lines = ["digraph fsa {", "  rankdir=LR;", '  node [fontname="Helvetica", fontsize=11];',
             '  edge [fontname="Helvetica", fontsize=10];']
    if title:
        lines.append(f"  label={_quote(title)}; labelloc=t;")
    lines.append('  __start [shape=point, width=0.12, label=""];')
    for state in fsa.states:
        label = "\n".join([state.name, f"[{state.skill}]",
                            *describe_params(state.params, specs.get(state.skill))])
        lines.append(f"  {_quote(state.name)} [shape=box, style=rounded, label={_quote(label)}"
                     f"{named(node_id(state.name))}];")
    for outcome in fsa.outcomes:
        colour = _OUTCOME_COLOURS.get(outcome, "#455a64")
        lines.append(f"  {_quote('@' + outcome)} [shape=doublecircle, color={_quote(colour)}, "
                     f"fontcolor={_quote(colour)}, label={_quote(outcome)}{named(node_id('@' + outcome))}];")
    lines.append(f"  __start -> {_quote(fsa.start)};")
    for state in fsa.states:
        merged: dict[str, list[str]] = {}
        for outcome, target in state.transitions:
            node = target if target in fsa else "@" + target
            merged.setdefault(node, []).append(outcome)
        for node, outcomes in merged.items():
            lines.append(f"  {_quote(state.name)} -> {_quote(node)} [label={_quote(', '.join(outcomes))}"
                         f"{named(edge_id(state.name, node))}];")
    lines.append("}")
    return "\n".join(lines) + "\n"


def _dot(dot: str, fmt: str) -> bytes:
    exe = shutil.which("dot")
    if exe is None:
        raise FsaEvolveError("Graphviz 'dot' is not installed (Debian package graphviz; make installs it)")
    done = subprocess.run([exe, f"-T{fmt}"], input=dot.encode(), capture_output=True, timeout=60)
    if done.returncode != 0:
        raise FsaEvolveError(f"dot failed: {done.stderr.decode(errors='replace').strip()}")
    return done.stdout


def svg_text(dot: str) -> str:
    """The drawing as an SVG document's text (the ``<svg>`` element, without the XML prologue)."""
    text = _dot(dot, "svg").decode("utf-8")
    return text[text.index("<svg"):]


def render(dot: str, out: str | Path) -> Path:
    """Write ``out`` as PNG or SVG, chosen by its suffix."""
    out = Path(out)
    fmt = out.suffix.lower().lstrip(".")
    if fmt not in ("png", "svg"):
        raise FsaEvolveError(f"{out}: pictures are written as .png or .svg, not '{out.suffix}'")
    write_atomic(out, _dot(dot, fmt))
    return out
