"""Building and checking reachability maps with IK on the PR2 model.

For an object (a box, default 6 x 6 x 10 cm) standing on the table at (x, y) in the base
frame, each mode asks for one tool pose:

- ``push``: the fingertips 2 cm behind the object, 4 cm above the table, pointing forward;
- ``top_grasp``: the fingertips 3 cm below the object's top, pointing down;
- ``side_grasp``: the fingertips at the object's centre, pointing horizontally away from
  the shoulder.

A pose is reachable if IK finds joints within limits that put the tool there (2 mm per
axis, approach axis within 0.2 rad) without touching the table or the robot itself.
"""

from __future__ import annotations

import hashlib
import math
import operator
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from fsa_evolve import __version__
from fsa_evolve.drake.pr2 import MODEL_PATH, Pr2Kinematics, TableSpec
from fsa_evolve.evaluation import make_rng
from fsa_evolve.executors import Executor
from fsa_evolve.reachability import MODES, ReachabilityMap

SHOULDER_B = (-0.05, -0.188)  # the right shoulder's pan axis in the base frame (x, y)
APPROACH_TOLERANCE = 0.2
IK_SEEDS = 12  # random restarts after the nominal guess: with 6, two runs disagreed on 2.3 % of push poses
MAP_SEED = 20261214


@dataclass(frozen=True)
class ObjectSpec:
    depth: float = 0.06  # along x
    width: float = 0.06
    height: float = 0.10


def tool_target(mode: str, x: float, y: float, table: TableSpec, obj: ObjectSpec) -> tuple[list[float], list[float]]:
    """(p_BT, approach axis in B) for one mode and object position."""
    top = table.height + obj.height
    if mode == "push":
        return [x - obj.depth / 2 - 0.02, y, table.height + 0.04], [1.0, 0.0, 0.0]
    if mode == "top_grasp":
        return [x, y, top - 0.03], [0.0, 0.0, -1.0]
    if mode == "side_grasp":
        dx, dy = x - SHOULDER_B[0], y - SHOULDER_B[1]
        norm = math.hypot(dx, dy)
        return [x, y, table.height + obj.height / 2], [dx / norm, dy / norm, 0.0]
    raise ValueError(f"unknown mode {mode!r}; modes: {', '.join(MODES)}")


def model_digest() -> str:
    """Checksum of the robot model: a map built from another model must be rebuilt."""
    return hashlib.sha256(MODEL_PATH.read_bytes()).hexdigest()


_KINEMATICS: dict[TableSpec, Pr2Kinematics] = {}


def kinematics(table: TableSpec) -> Pr2Kinematics:
    """One model per table per process (building one takes about 50 ms)."""
    if table not in _KINEMATICS:
        _KINEMATICS[table] = Pr2Kinematics(table)
    return _KINEMATICS[table]


def query(mode: str, x: float, y: float, *, table: TableSpec, obj: ObjectSpec,
          rng: np.random.Generator) -> bool:
    kin = kinematics(table)
    p_BT, axis = tool_target(mode, x, y, table, obj)
    return kin.ik(p_BT, x_axis_B=axis, angle_tolerance=APPROACH_TOLERANCE,
                  seeds=kin.random_seeds(IK_SEEDS, rng=rng)).reachable


@dataclass(frozen=True)
class RowJob:
    """All modes along one row of the grid (fixed x); picklable for an executor."""

    i: int
    x: float
    ys: tuple[float, ...]
    table: TableSpec
    obj: ObjectSpec
    seed: int

    def __call__(self) -> np.ndarray:
        out = np.zeros((len(MODES), len(self.ys)), dtype=bool)
        for m, mode in enumerate(MODES):
            for j, y in enumerate(self.ys):
                out[m, j] = query(mode, self.x, y, table=self.table, obj=self.obj,
                                  rng=make_rng(self.seed, m, self.i, j))
        return out


def build_map(
    *,
    executor: Executor,
    step: float = 0.025,
    x_range: tuple[float, float] = (0.40, 1.10),
    y_range: tuple[float, float] = (-1.00, 0.60),
    table: TableSpec = TableSpec(),
    obj: ObjectSpec = ObjectSpec(),
    seed: int = MAP_SEED,
    progress: Callable[[int, int], None] | None = None,
) -> ReachabilityMap:
    def axis(lo: float, hi: float) -> np.ndarray:  # cell centres from lo, none beyond hi
        return np.round(lo + step * np.arange(int(np.floor((hi - lo) / step + 1e-9)) + 1), 6)

    xs, ys = axis(*x_range), axis(*y_range)
    jobs = [RowJob(i, float(x), tuple(float(y) for y in ys), table, obj, seed) for i, x in enumerate(xs)]
    rows: list[np.ndarray] = []
    batch = max(1, 2 * executor.workers)
    for start in range(0, len(jobs), batch):  # batches, so a progress bar can move
        rows.extend(executor.map(operator.call, jobs[start:start + batch]))
        if progress is not None:
            progress(len(rows), len(jobs))
    stacked = np.stack(rows, axis=1)  # (modes, x, y)
    meta = {
        "built_with": f"fsa_evolve {__version__}", "model": MODEL_PATH.name,
        "model_sha256": model_digest(), "step": step,
        "table": table.__dict__, "object": obj.__dict__, "seed": seed, "ik_seeds": IK_SEEDS,
        "approach_tolerance": APPROACH_TOLERANCE, "frame": "base_footprint; object centre (x, y)",
    }
    return ReachabilityMap(xs, ys, {mode: stacked[m] for m, mode in enumerate(MODES)}, meta)


@dataclass(frozen=True)
class CheckJob:
    points: tuple[tuple[float, float], ...]
    table: TableSpec
    obj: ObjectSpec
    seed: int
    first: int

    def __call__(self) -> list[list[bool]]:
        return [[query(mode, x, y, table=self.table, obj=self.obj, rng=make_rng(self.seed, 99, self.first + k, m))
                 for m, mode in enumerate(MODES)] for k, (x, y) in enumerate(self.points)]


def check_map(rmap: ReachabilityMap, *, executor: Executor, points: int = 300, seed: int = 1) -> dict[str, Any]:
    """Agreement of map lookups with direct IK at random held-out points inside the grid."""
    rng = np.random.default_rng(seed)
    pts = np.column_stack([rng.uniform(rmap.xs[0], rmap.xs[-1], points), rng.uniform(rmap.ys[0], rmap.ys[-1], points)])
    table = TableSpec(**rmap.meta["table"])
    obj = ObjectSpec(**rmap.meta["object"])
    chunks = np.array_split(np.arange(points), max(1, 4 * executor.workers))
    jobs = [CheckJob(tuple(map(tuple, pts[c])), table, obj, seed, int(c[0])) for c in chunks if len(c)]
    direct = [row for part in executor.map(operator.call, jobs) for row in part]
    report: dict[str, Any] = {"points": points}
    for m, mode in enumerate(MODES):
        hits = [rmap.reachable(mode, x, y) == d[m] for (x, y), d in zip(pts, direct)]
        report[mode] = {"agreement": float(np.mean(hits)),
                        "reachable_direct": float(np.mean([d[m] for d in direct]))}
    report["agreement"] = float(np.mean([report[mode]["agreement"] for mode in MODES]))
    return report

