"""FSA parameter files: YAML that both this package and ``rosparam load`` read.

Loading checks everything before anything runs and fails with one line naming the
file, the place in it, what was wrong, and what would have been accepted.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Mapping

import yaml

from fsa_evolve import __version__
from fsa_evolve.atomic import write_atomic
from fsa_evolve.errors import InputError
from fsa_evolve.fsa import FsaError, SkillFsa, State, validate_fsa
from fsa_evolve.skills import SkillSpec
from fsa_evolve.inputs import read_yaml

FORMAT = "fsa_evolve/skill_fsa"
VERSION = 1
_TOP_KEYS = ("format", "version", "task", "start", "outcomes", "states", "provenance")
MAX_FILE_STATES = 1000  # far beyond any evolved FSA (the GA caps at max_states); bounds a pathological file
_STATE_KEYS = ("skill", "params", "transitions")


def dump_fsa(fsa: SkillFsa, *, task: str, provenance: Mapping[str, Any] | None = None) -> str:
    """``fsa`` as the text of an FSA file (YAML: format, version, task, start, outcomes, states,
    provenance), parameters normalised to 0 .. 1 as the genome holds them; ``provenance`` adds
    to the package version it records."""
    states = {
        state.name: {
            "skill": state.skill,
            "params": [float(p) for p in state.params],
            "transitions": dict(state.transitions),
        }
        for state in fsa.states
    }
    document = {
        "format": FORMAT,
        "version": VERSION,
        "task": task,
        "start": fsa.start,
        "outcomes": list(fsa.outcomes),
        "states": states,
        "provenance": {"package_version": __version__, **(provenance or {})},
    }
    return yaml.safe_dump(document, sort_keys=False, default_flow_style=None, width=100)


def save_fsa(path: str | Path, fsa: SkillFsa, *, task: str, provenance: Mapping[str, Any] | None = None) -> None:
    """Write ``dump_fsa``'s text to ``path`` atomically (a reader never sees half a file)."""
    write_atomic(path, dump_fsa(fsa, task=task, provenance=provenance))


def read_fsa_document(path: str | Path) -> dict[str, Any]:
    """The file's top-level mapping, with the format and version checked."""
    return check_fsa_document(read_yaml(path, what="FSA file"), str(path))


def check_fsa_document(data: Any, source: str) -> dict[str, Any]:
    """A top-level mapping (from a file or the parameter server) with format and version checked."""
    if not isinstance(data, dict):
        raise InputError(source, "an FSA file is a YAML mapping with keys " + ", ".join(_TOP_KEYS))
    if data.get("format") != FORMAT:
        raise InputError(source, f"{data.get('format')!r} is not '{FORMAT}'", "format")
    if data.get("version") != VERSION:
        raise InputError(source, f"version {data.get('version')!r} is unknown; this fsa_evolve reads "
                         f"version {VERSION}", "version")
    for key in data:
        if key not in _TOP_KEYS:
            raise InputError(source, f"unknown key; keys: {', '.join(_TOP_KEYS)}", str(key))
    return data


def parse_fsa(data: dict[str, Any], specs: Mapping[str, SkillSpec], *, source: str) -> SkillFsa:
    """An FSA from a file's mapping, validated against the skills in ``specs``."""
    if "start" not in data:
        raise InputError(source, "missing: name the state the machine starts in", "start")
    if not isinstance(data["start"], str):
        raise InputError(source, f"{data['start']!r} is not a state name", "start")
    outcomes = data.get("outcomes", ["succeeded", "failed"])
    if not isinstance(outcomes, list) or not outcomes or not all(isinstance(o, str) for o in outcomes):
        raise InputError(source, "a non-empty list of outcome names, e.g. [succeeded, failed]", "outcomes")
    raw_states = data.get("states")
    if not isinstance(raw_states, dict) or not raw_states:
        raise InputError(source, "a mapping of state names to {skill, params, transitions}", "states")
    if len(raw_states) > MAX_FILE_STATES:
        raise InputError(source, f"{len(raw_states)} states; an FSA file may have at most {MAX_FILE_STATES}", "states")
    states = []
    for name, body in raw_states.items():
        where = f"states.{name}"
        if not isinstance(name, str):
            raise InputError(source, f"state name {name!r} is not a string", "states")
        if not isinstance(body, dict):
            raise InputError(source, "a state is a mapping with keys skill, params, transitions", where)
        for key in body:
            if key not in _STATE_KEYS:
                raise InputError(source, f"unknown key; keys: {', '.join(_STATE_KEYS)}", f"{where}.{key}")
        skill = body.get("skill")
        if not isinstance(skill, str):
            raise InputError(source, "missing or not a skill name", f"{where}.skill")
        params = body.get("params", [])
        if not isinstance(params, list):
            raise InputError(source, "a list of numbers in [0, 1]", f"{where}.params")
        for i, p in enumerate(params):
            if isinstance(p, bool) or not isinstance(p, (int, float)) or not math.isfinite(p) \
                    or not 0.0 <= p <= 1.0:
                raise InputError(source, f"{p!r} is not a number in [0, 1]", f"{where}.params[{i}]")
        transitions = body.get("transitions")
        if not isinstance(transitions, dict):
            raise InputError(source, "a mapping of outcomes to states or machine outcomes",
                             f"{where}.transitions")
        for outcome, target in transitions.items():
            if not isinstance(outcome, str) or not isinstance(target, str):
                raise InputError(source, f"{outcome!r}: {target!r} is not outcome: target",
                                 f"{where}.transitions")
        states.append(State(name, skill, tuple(float(p) for p in params), tuple(transitions.items())))
    fsa = SkillFsa(data["start"], tuple(states), tuple(outcomes))
    try:
        validate_fsa(fsa, specs)
    except FsaError as exc:
        raise InputError(source, exc.what, exc.where) from None
    return fsa


def load_fsa(path: str | Path, specs: Mapping[str, SkillSpec]) -> SkillFsa:
    return parse_fsa(read_fsa_document(path), specs, source=str(path))
