"""Building and checking reachability maps with IK on the PR2 model.

For an object (a box, default 6 x 6 x 10 cm) standing on the table at (x, y) in the base
frame, each mode asks for one tool pose:

- ``push``: the fingertips 2 cm behind the object, 4 cm above the table, pointing forward;
- ``top_grasp``: the fingertips 3 cm below the object's top, pointing down;
- ``side_grasp``: the fingertips at the object's centre, pointing horizontally away from
  the shoulder.

The top-down layers ask for the tool itself at (x, y, z), pointing down, for each height of
``TOP_DOWN_HEIGHTS``: the poses a grasp lifts through and a place carries through.

A pose is reachable if IK finds joints within limits that put the tool there (2 mm per
axis, approach axis within 0.2 rad) without touching the table or the robot itself. Each
query draws its IK restarts from its own stream, keyed by mode (or layer) and cell, so a
part of a map built alone equals the same part of a full build.
"""

from __future__ import annotations

import hashlib
import math
import operator
import re
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from fsa_evolve import __version__
from fsa_evolve.drake.pr2 import MODEL_PATH, Pr2Kinematics, TableSpec
from fsa_evolve.streams import MapStream, make_rng
from fsa_evolve.executors import Executor, stream
from fsa_evolve.reachability import MODES, TOP_DOWN_HEIGHTS, TOP_GRASP_DEPTH, ReachabilityMap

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
        return [x, y, top - TOP_GRASP_DEPTH], [0.0, 0.0, -1.0]
    if mode == "side_grasp":
        dx, dy = x - SHOULDER_B[0], y - SHOULDER_B[1]
        norm = math.hypot(dx, dy)
        return [x, y, table.height + obj.height / 2], [dx / norm, dy / norm, 0.0]
    raise ValueError(f"unknown mode {mode!r}; modes: {', '.join(MODES)}")


def model_digest() -> str:
    """Checksum of the robot model without its XML comments (what Drake parses): a map built
    from another model must be rebuilt."""
    text = re.sub(r"<!--.*?-->", "", MODEL_PATH.read_text(encoding="utf-8"), flags=re.DOTALL)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


_KINEMATICS: dict[TableSpec, Pr2Kinematics] = {}


def kinematics(table: TableSpec) -> Pr2Kinematics:
    """One model per table per process (building one takes about 50 ms)."""
    if table not in _KINEMATICS:
        _KINEMATICS[table] = Pr2Kinematics(table)
    return _KINEMATICS[table]


def query(mode: str, x: float, y: float, *, table: TableSpec, obj: ObjectSpec,
          rng: np.random.Generator) -> bool:
    p_BT, axis = tool_target(mode, x, y, table, obj)
    return _ik(p_BT, axis, table, rng)


def query_down(x: float, y: float, z: float, *, table: TableSpec, rng: np.random.Generator) -> bool:
    """The tool at (x, y, z) in the base frame, pointing down."""
    return _ik([x, y, z], [0.0, 0.0, -1.0], table, rng)


def _ik(p_BT: list[float], axis: list[float], table: TableSpec, rng: np.random.Generator) -> bool:
    kin = kinematics(table)
    return kin.ik(p_BT, x_axis_B=axis, angle_tolerance=APPROACH_TOLERANCE,
                  seeds=kin.random_seeds(IK_SEEDS, rng=rng)).reachable


def _down_rng(seed: int, layer: int, i: int, j: int) -> np.random.Generator:
    return make_rng(seed, MapStream.LAYERS + layer, i, j)


@dataclass(frozen=True)
class RowJob:
    """All modes and layers along one row of the grid (fixed x); picklable for an executor.
    Rows of ``modes`` first, then one per height of ``zs``."""

    i: int
    x: float
    ys: tuple[float, ...]
    table: TableSpec
    obj: ObjectSpec
    seed: int
    modes: tuple[str, ...] = MODES
    zs: tuple[float, ...] = TOP_DOWN_HEIGHTS

    def __call__(self) -> np.ndarray:
        out = np.zeros((len(self.modes) + len(self.zs), len(self.ys)), dtype=bool)
        for m, mode in enumerate(self.modes):
            for j, y in enumerate(self.ys):
                out[m, j] = query(mode, self.x, y, table=self.table, obj=self.obj,
                                  rng=make_rng(self.seed, MapStream[mode.upper()], self.i, j))
        for k, z in enumerate(self.zs):
            for j, y in enumerate(self.ys):
                out[len(self.modes) + k, j] = query_down(self.x, y, z, table=self.table,
                                                         rng=_down_rng(self.seed, k, self.i, j))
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
    base: ReachabilityMap | None = None,
) -> ReachabilityMap:
    """The map over the grid; with ``base`` (a map of the same grid and settings), only the
    top-down layers are computed and its mode grids are kept (what a full build would give)."""
    def axis(lo: float, hi: float) -> np.ndarray:  # cell centres from lo, none beyond hi
        return np.round(lo + step * np.arange(int(np.floor((hi - lo) / step + 1e-9)) + 1), 6)

    xs, ys = axis(*x_range), axis(*y_range)
    modes = MODES
    if base is not None:
        same = (base.xs.shape == xs.shape and np.allclose(base.xs, xs) and base.ys.shape == ys.shape
                and np.allclose(base.ys, ys) and base.meta.get("seed") == seed
                and base.meta.get("table") == table.__dict__ and base.meta.get("object") == obj.__dict__)
        if not same:
            raise ValueError("the base map was built over another grid or with other settings")
        modes = ()
    jobs = [RowJob(i, float(x), tuple(float(y) for y in ys), table, obj, seed, modes) for i, x in enumerate(xs)]
    rows: list[np.ndarray] = []
    for row in stream(executor, operator.call, jobs):
        rows.append(row)
        if progress is not None:
            progress(len(rows), len(jobs))
    stacked = np.stack(rows, axis=1)  # (modes + layers, x, y)
    meta = {
        "built_with": f"fsa_evolve {__version__}", "model": MODEL_PATH.name,
        "model_sha256": model_digest(), "step": step,
        "table": table.__dict__, "object": obj.__dict__, "seed": seed, "ik_seeds": IK_SEEDS,
        "approach_tolerance": APPROACH_TOLERANCE,
        "frame": "base_footprint; object centre (x, y); top_down: the tool (x, y, z)",
    }
    grids = base.grids if base is not None else {mode: stacked[m] for m, mode in enumerate(MODES)}
    if base is not None:
        meta = {**base.meta, **{k: v for k, v in meta.items() if k not in ("built_with",)},
                "top_down_built_with": meta["built_with"]}
    top_down = np.moveaxis(stacked[len(modes):], 0, -1)  # (x, y, layers)
    return ReachabilityMap(xs, ys, grids, meta, np.array(TOP_DOWN_HEIGHTS), top_down)


@dataclass(frozen=True)
class CheckJob:
    points: tuple[tuple[float, float], ...]
    table: TableSpec
    obj: ObjectSpec
    seed: int
    first: int

    zs: tuple[float, ...] = ()  # one height per point, for a top-down query

    def __call__(self) -> list[list[bool]]:
        return [[query(mode, x, y, table=self.table, obj=self.obj, rng=make_rng(self.seed, MapStream.CHECK, self.first + k, m))
                 for m, mode in enumerate(MODES)]
                + [query_down(x, y, self.zs[k], table=self.table, rng=make_rng(self.seed, MapStream.CHECK, self.first + k, 99))]
                for k, (x, y) in enumerate(self.points)]


def check_map(rmap: ReachabilityMap, *, executor: Executor, points: int = 300, seed: int = 1) -> dict[str, Any]:
    """Agreement of map lookups with direct IK at random held-out points inside the grid."""
    rng = make_rng(seed)  # the check seed's root stream; the map's IK draws from its MapStream children
    pts = np.column_stack([rng.uniform(rmap.xs[0], rmap.xs[-1], points), rng.uniform(rmap.ys[0], rmap.ys[-1], points)])
    zs = rng.choice(rmap.zs, points)  # top-down checks on the layers: between them the map brackets
    table = TableSpec(**rmap.meta["table"])
    obj = ObjectSpec(**rmap.meta["object"])
    chunks = np.array_split(np.arange(points), max(1, 4 * executor.workers))
    jobs = [CheckJob(tuple(map(tuple, pts[c])), table, obj, seed, int(c[0]), tuple(float(z) for z in zs[c]))
            for c in chunks if len(c)]
    direct = [row for part in executor.map(operator.call, jobs) for row in part]
    report: dict[str, Any] = {"points": points}
    looked_up = [[rmap.reachable(mode, x, y) for mode in MODES] + [rmap.reachable_down(x, y, z)]
                 for (x, y), z in zip(pts, zs)]
    for m, mode in enumerate((*MODES, "top_down")):
        report[mode] = {"agreement": float(np.mean([a[m] == d[m] for a, d in zip(looked_up, direct)])),
                        "reachable_direct": float(np.mean([d[m] for d in direct])),
                        "false_reachable": float(np.mean([a[m] and not d[m] for a, d in zip(looked_up, direct)]))}
    report["agreement"] = float(np.mean([report[mode]["agreement"] for mode in (*MODES, "top_down")]))
    return report

