"""The symbolic world's odds as measured in physics: a calibration file and what it holds.

``fsa-evolve calibrate --task T`` (``fsa_evolve.drake.calibrate``) runs the skills in the
continuous Drake world and counts, for each skill, how often the physics did what; this
module turns those counts into the odds the calibrated symbolic world draws
(``fsa_evolve.tasks.manipulation.CalibratedWorld``) and reads and writes the file.

Each odd is a ``Rate`` (successes of trials, with its 95 % Wilson interval), kept apart by the
region of the attempt: ``met`` when the symbolic world's own checks pass on the state (the
estimate within ``AIM_TOLERANCE``, the path in the reachability map, an upright object the
gripper spans, for a place a support that holds it), ``off_aim`` when all but the aim pass
(the path checked where the estimate says the object is), ``short`` when the path fails but
would pass farther out on the same line (the object nearer than the map's reach), ``unmet``
otherwise (beyond or beside it); a push also by its distance (``distance_bins``). A third region is the retry: the same skill on the same
object again after a failure, with nothing moved in between (robot, object, hand), whose odds
physics makes far from a fresh coin (an arm that could not reach still cannot). ``spread`` is
the box of the robot's base frame in which the attempted objects stood: outside it nothing
was measured, and an attempt that misses the checks fails there, as in the uncalibrated
world. A skill with no trials at all is not calibrated: the world
keeps its uncalibrated rule for it. Otherwise an odd with no trials in its cell takes the
pooled rate of its row over all bins (a push); a ``success_met`` with no trials at all is
refused, while any other empty success is 0 (the uncalibrated rule: an attempt that fails the
checks fails), and so is an odd given a failure that never happened
(``topple``, ``let_go``).

- ``push``: the five successes (``success_met``, ``success_off_aim``, ``success_short``,
  ``success_unmet``, ``success_retry``) per distance bin (moved at least 5 cm, upright),
  ``topple`` per bin (knocked over, given a failed push);
- ``grasp``: the five successes and ``topple`` (given a failed grasp);
- ``place``: the five successes, ``let_go`` (the hand opened, given a failed place),
  ``topple_top`` and ``topple_bottom`` (knocked over, given a failed place that let go).

Retries count only in ``success_retry``; the other cells count first attempts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Mapping

import yaml

from fsa_evolve.atomic import write_atomic
from fsa_evolve.errors import InputError
from fsa_evolve.evaluation import wilson_interval
from fsa_evolve.inputs import read_yaml

FORMAT = "fsa_evolve/calibration"
VERSION = 1
PUSH_BINS = (0.06, 0.095, 0.13, 0.165, 0.20)  # metres: the push skill's range in four bins
SUCCESSES = ("success_met", "success_off_aim", "success_short", "success_unmet", "success_retry")
SKILLS = {"push": (*SUCCESSES, "topple"), "grasp": (*SUCCESSES, "topple"),
          "place": (*SUCCESSES, "let_go", "topple_top", "topple_bottom")}
Spread = tuple[tuple[float, float], tuple[float, float]]  # ((x lo, x hi), (y lo, y hi)), metres, base frame
NOWHERE: Spread = ((0.0, 0.0), (0.0, 0.0))


@dataclass(frozen=True)
class Rate:
    """``successes`` of ``trials``, and its 95 % Wilson interval."""

    successes: int
    trials: int

    @property
    def value(self) -> float:
        return self.successes / self.trials if self.trials else math.nan

    @property
    def ci95(self) -> tuple[float, float]:
        return wilson_interval(self.successes, self.trials)

    def __add__(self, other: "Rate") -> "Rate":
        return Rate(self.successes + other.successes, self.trials + other.trials)

    def as_dict(self) -> dict[str, Any]:
        low, high = self.ci95
        return {"rate": round(self.value, 4) if self.trials else None, "successes": self.successes,
                "trials": self.trials, "ci95": [round(low, 4), round(high, 4)]}


def _pooled(rates: Iterable[Rate]) -> Rate:
    total = Rate(0, 0)
    for rate in rates:
        total = total + rate
    return total


@dataclass(frozen=True)
class Calibration:
    """The measured odds of one task's skills (see the module's docstring)."""

    task: str
    push: Mapping[str, tuple[Rate, ...]]  # each a Rate per distance bin
    grasp: Mapping[str, Rate]
    place: Mapping[str, Rate]
    distance_bins: tuple[float, ...] = PUSH_BINS
    spread: Spread = NOWHERE  # where the attempted objects stood, in the robot's base frame
    provenance: Mapping[str, Any] = field(default_factory=dict, compare=False)
    source: str = field(default="", compare=False)  # the file it was read from

    def push_bin(self, distance: float) -> int:
        bins = self.distance_bins
        for k in range(len(bins) - 2, -1, -1):
            if distance >= bins[k]:
                return k
        return 0

    def within(self, x: float, y: float) -> bool:
        """Whether a base-frame point lies where the calibration's objects stood."""
        (xlo, xhi), (ylo, yhi) = self.spread
        return xlo <= x <= xhi and ylo <= y <= yhi

    def calibrated(self, skill: str) -> bool:
        """Whether the file measured ``skill`` at all (else the world keeps its uncalibrated rule)."""
        table = getattr(self, skill)
        cells = [table[name] for name in ("success_met", "success_unmet")]
        return any(_pooled(cell if isinstance(cell, tuple) else (cell,)).trials for cell in cells)

    def odds(self, skill: str, name: str, distance: float | None = None) -> float:
        """The odd ``name`` of ``skill`` (a push's in the bin of ``distance``)."""
        if skill == "push":
            rates = self.push[name]
            rate = rates[self.push_bin(distance if distance is not None else self.distance_bins[0])]
            if not rate.trials:
                rate = _pooled(rates)
        else:
            rate = getattr(self, skill)[name]
        return rate.value if rate.trials else 0.0  # (success_met is never empty: see check)

    def check(self, where: str = "") -> None:
        """Refuse a calibrated skill whose ``success_met`` has no trials (for a push: in no bin)."""
        where = where or self.source or f"calibration of {self.task}"
        for skill in SKILLS:
            cell = getattr(self, skill)["success_met"]
            if self.calibrated(skill) and not _pooled(cell if isinstance(cell, tuple) else (cell,)).trials:
                raise InputError(where, "no trials: calibrate with more samples", f"{skill}.success_met")

    def as_document(self) -> dict[str, Any]:
        return {"format": FORMAT, "version": VERSION, "task": self.task, "provenance": dict(self.provenance),
                "spread": {"x": list(self.spread[0]), "y": list(self.spread[1])},
                "push": {"distance_bins": list(self.distance_bins),
                         **{name: [r.as_dict() for r in rates] for name, rates in self.push.items()}},
                "grasp": {name: rate.as_dict() for name, rate in self.grasp.items()},
                "place": {name: rate.as_dict() for name, rate in self.place.items()}}

    def save(self, path: str | Path, header: str = "") -> None:
        text = yaml.dump(_cells(self.as_document()), Dumper=_Dumper, sort_keys=False, width=110,
                         default_flow_style=None)
        write_atomic(path, header + text)


class _Cell(dict):
    """A rate's mapping, written on one line."""


def _cells(value: Any) -> Any:
    if isinstance(value, dict):
        inner = {k: _cells(v) for k, v in value.items()}
        return _Cell(inner) if "successes" in value else inner
    if isinstance(value, list):
        return [_cells(v) for v in value]
    return value


class _Dumper(yaml.SafeDumper):
    pass


_Dumper.add_representer(_Cell, lambda dumper, data: dumper.represent_mapping("tag:yaml.org,2002:map", data,
                                                                             flow_style=True))


def _rate(value: Any, source: str, where: str) -> Rate:
    if not isinstance(value, dict) or "successes" not in value or "trials" not in value:
        raise InputError(source, "a mapping with successes and trials", where)
    s, n = value["successes"], value["trials"]
    if not (isinstance(s, int) and isinstance(n, int) and not isinstance(s, bool) and not isinstance(n, bool)
            and 0 <= s <= n):
        raise InputError(source, f"successes {s!r} of trials {n!r}: whole numbers, 0 <= successes <= trials", where)
    return Rate(s, n)


def _spread(value: Any, source: str) -> Spread:
    ok = isinstance(value, dict) and set(value) == {"x", "y"} and all(
        isinstance(v, list) and len(v) == 2 and all(isinstance(b, (int, float)) and not isinstance(b, bool)
                                                    and math.isfinite(b) for b in v) and v[0] <= v[1]
        for v in value.values())
    if not ok:
        raise InputError(source, "a mapping x: [lo, hi], y: [lo, hi] in metres, lo <= hi", "spread")
    return (float(value["x"][0]), float(value["x"][1])), (float(value["y"][0]), float(value["y"][1]))


def parse_calibration(data: Any, source: str) -> Calibration:
    """A calibration from a file's mapping; every field checked, with its place named."""
    if not isinstance(data, dict):
        raise InputError(source, "a calibration file is a YAML mapping with keys format, version, task, "
                                 "provenance, spread, push, grasp, place")
    if data.get("format") != FORMAT:
        raise InputError(source, f"{data.get('format')!r} is not '{FORMAT}'", "format")
    if data.get("version") != VERSION:
        raise InputError(source, f"version {data.get('version')!r} is unknown; this fsa_evolve reads version "
                                 f"{VERSION}", "version")
    unknown = sorted(set(data) - {"format", "version", "task", "provenance", "spread", *SKILLS})
    if unknown:
        raise InputError(source, "unknown key", str(unknown[0]))
    if not isinstance(data.get("task"), str):
        raise InputError(source, "the name of the task it was measured for", "task")
    tables: dict[str, Any] = {"spread": _spread(data.get("spread"), source)}
    for skill, names in SKILLS.items():
        section = data.get(skill)
        if not isinstance(section, dict):
            raise InputError(source, f"a mapping with {', '.join(names)}", skill)
        extra = sorted(set(section) - set(names) - ({"distance_bins"} if skill == "push" else set()))
        if extra:
            raise InputError(source, f"unknown key; keys: {', '.join(names)}", f"{skill}.{extra[0]}")
        if skill == "push":
            bins = section.get("distance_bins")
            if not (isinstance(bins, list) and len(bins) >= 2 and all(isinstance(b, (int, float)) for b in bins)
                    and all(math.isfinite(b) for b in bins) and all(a < b for a, b in zip(bins, bins[1:]))):
                raise InputError(source, "at least two finite distances in metres, increasing", "push.distance_bins")
            tables["distance_bins"] = tuple(float(b) for b in bins)
            rows = {}
            for name in names:
                row = section.get(name)
                if not isinstance(row, list) or len(row) != len(bins) - 1:
                    raise InputError(source, f"one rate per distance bin ({len(bins) - 1})", f"push.{name}")
                rows[name] = tuple(_rate(v, source, f"push.{name}[{k}]") for k, v in enumerate(row))
            tables["push"] = rows
        else:
            missing = [name for name in names if name not in section]
            if missing:
                raise InputError(source, "missing", f"{skill}.{missing[0]}")
            tables[skill] = {name: _rate(section[name], source, f"{skill}.{name}") for name in names}
    provenance = data.get("provenance") or {}
    if not isinstance(provenance, dict):
        raise InputError(source, "a mapping", "provenance")
    calibration = Calibration(task=data["task"], provenance=provenance, source=source, **tables)
    calibration.check()
    return calibration


def load_calibration(path: str | Path) -> Calibration:
    return parse_calibration(read_yaml(path, what="calibration file"), str(path))


def from_records(task: str, records: Iterable[Mapping[str, Any]], *, bins: tuple[float, ...] = PUSH_BINS,
                 provenance: Mapping[str, Any] | None = None) -> Calibration:
    """Count the attempts of calibration samples (``fsa_evolve.drake.calibrate``) into odds."""
    nb = len(bins) - 1
    push = {name: [Rate(0, 0)] * nb for name in SKILLS["push"]}
    grasp = {name: Rate(0, 0) for name in SKILLS["grasp"]}
    place = {name: Rate(0, 0) for name in SKILLS["place"]}
    probe = Calibration(task, {}, {}, {}, distance_bins=bins)
    xs: list[float] = []
    ys: list[float] = []
    for record in records:
        for a in record.get("attempts", ()):
            ok = a["outcome"] == "succeeded"
            region = _region(a)
            knocked = a["after"].get(a["object"]) == "toppled"
            if "at" in a:
                xs.append(a["at"][0])
                ys.append(a["at"][1])
            if a.get("retry"):
                if a["skill"] == "push":
                    k = probe.push_bin(a["distance"])
                    push[region][k] = push[region][k] + Rate(int(ok), 1)
                else:
                    table = grasp if a["skill"] == "grasp" else place
                    table[region] = table[region] + Rate(int(ok), 1)
                continue
            if a["skill"] == "push":
                k = probe.push_bin(a["distance"])
                push[region][k] = push[region][k] + Rate(int(ok), 1)
                if not ok:
                    push["topple"][k] = push["topple"][k] + Rate(int(knocked), 1)
            elif a["skill"] == "grasp":
                grasp[region] = grasp[region] + Rate(int(ok), 1)
                if not ok:
                    grasp["topple"] = grasp["topple"] + Rate(int(knocked), 1)
            elif a["skill"] == "place":
                place[region] = place[region] + Rate(int(ok), 1)
                if not ok:
                    place["let_go"] = place["let_go"] + Rate(int(a["let_go"]), 1)
                    if a["let_go"]:
                        place["topple_top"] = place["topple_top"] + Rate(int(a["after"][a["top"]] == "toppled"), 1)
                        place["topple_bottom"] = place["topple_bottom"] + Rate(int(knocked), 1)
    spread = ((round(min(xs), 4), round(max(xs), 4)), (round(min(ys), 4), round(max(ys), 4))) if xs else NOWHERE
    return Calibration(task, {name: tuple(rows) for name, rows in push.items()}, grasp, place, distance_bins=bins,
                       spread=spread, provenance=dict(provenance or {}))


def _region(attempt: Mapping[str, Any]) -> str:
    if attempt.get("retry"):
        return "success_retry"
    return f"success_{attempt['region']}"


def _cell(calibration: Calibration, attempt: Mapping[str, Any]) -> Rate:
    region = _region(attempt)
    if attempt["skill"] == "push":
        rates = calibration.push[region]
        rate = rates[calibration.push_bin(attempt["distance"])]
        return rate if rate.trials else _pooled(rates)
    return getattr(calibration, attempt["skill"])[region]


def held_out(calibration: Calibration, records: Iterable[Mapping[str, Any]]) -> dict[str, dict[str, Any]]:
    """Per skill, on held-out attempts (sampled ``against`` the calibration): the physics'
    success rate with its 95 % interval, the calibrated symbolic world's rate on the same
    states, and the calibration's own interval for those states (the mean of the bounds of
    each attempt's cell)."""
    rows: dict[str, dict[str, Any]] = {}
    by_skill: dict[str, list[Mapping[str, Any]]] = {}
    for record in records:
        for attempt in record.get("attempts", ()):
            by_skill.setdefault(attempt["skill"], []).append(attempt)
    for skill, attempts in by_skill.items():
        if not calibration.calibrated(skill):
            continue
        physics = Rate(sum(a["outcome"] == "succeeded" for a in attempts), len(attempts))
        bounds = [_cell(calibration, a).ci95 for a in attempts]
        rows[skill] = {"physics": physics.as_dict(),
                       "symbolic": round(sum(a["symbolic_success"] for a in attempts) / len(attempts), 4),
                       "calibration_ci95": [round(sum(b[0] for b in bounds) / len(bounds), 4),
                                            round(sum(b[1] for b in bounds) / len(bounds), 4)]}
    return rows
