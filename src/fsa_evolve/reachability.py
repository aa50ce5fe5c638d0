"""Reachability maps: where the PR2's arm can push or grasp an object, relative to its base.

The map is built in Drake (``fsa_evolve.drake.reachability``) and read here, with numpy
only, by the symbolic simulator: its "reachable" comes from IK on the robot model, not from
a guessed radius. A map is a versioned ``.npz``: one boolean grid over (x, y) of the
object's centre in the base frame per mode, and the settings it was built with.

Version 2 adds the ``top_down`` layers: a boolean grid over (x, y, z) of the tool itself,
pointing straight down, at the heights a grasp or a place passes through (a bottle is
lifted and carried far higher than the 10 cm box of ``top_grasp``); version 1 maps lack
them and must be rebuilt.
"""

from __future__ import annotations

import io
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from fsa_evolve.atomic import write_atomic
from fsa_evolve.errors import InputError

FORMAT = "fsa_evolve.reachability"
VERSION = 2
MODES = ("push", "top_grasp", "side_grasp")
TOP_GRASP_DEPTH = 0.03  # the top_grasp pose: the fingertips this far below the object's top
# Tool heights above the floor of the top-down layers: from the lowest grip (a 8 cm box, its
# fingertips 2.5 cm below its top on a 75 cm table) to the highest carry (a bottle above a bag).
TOP_DOWN_HEIGHTS = (0.80, 0.85, 0.90, 0.95, 1.00, 1.05, 1.10)
# Beside this module, not via importlib.resources: under catkin, the package 'fsa_evolve' is a
# relay in the devel space whose own directory holds none of the package's data.
SHIPPED = Path(__file__).resolve().parent / "data" / "pr2_reachability.npz"


@dataclass(frozen=True)
class ReachabilityMap:
    xs: np.ndarray  # cell centres along x (forward), metres
    ys: np.ndarray  # cell centres along y (left), metres
    grids: dict[str, np.ndarray]  # mode -> bool[len(xs), len(ys)]
    meta: dict[str, Any]
    zs: np.ndarray  # tool heights of the top-down layers, metres above the floor
    top_down: np.ndarray  # bool[len(xs), len(ys), len(zs)]: the tool pointing down at (x, y, z)

    def _cell(self, x: float, y: float) -> tuple[int, int] | None:
        i = int(round((x - self.xs[0]) / (self.xs[1] - self.xs[0])))
        j = int(round((y - self.ys[0]) / (self.ys[1] - self.ys[0])))
        return (i, j) if 0 <= i < len(self.xs) and 0 <= j < len(self.ys) else None

    def reachable(self, mode: str, x: float, y: float) -> bool:
        """Whether the object at (x, y) in the base frame can be pushed / grasped (nearest cell)."""
        cell = self._cell(x, y)
        return cell is not None and bool(self.grids[mode][cell])

    def reachable_down(self, x: float, y: float, low: float, high: float | None = None) -> bool:
        """Whether the tool, pointing down over (x, y) in the base frame, reaches every height from
        ``low`` to ``high`` (default: ``low`` alone): the layers nearest to ``low`` and to
        ``high`` and all between must be reachable at the nearest cell, as the other modes are
        looked up. Unbiased on purpose: requiring all four cells around the point, and the layers
        bracketing the span, made a stack FSA that stacks 48 of 50 times in Drake look like 58 %
        symbolically (it works near the reach's edge). Beyond half a layer above or below the
        layers, or off the grid: not reachable."""
        high = low if high is None else high
        cell = self._cell(x, y)
        half = 0.5 * float(self.zs[1] - self.zs[0])
        if cell is None or low > high or low < self.zs[0] - half or high > self.zs[-1] + half:
            return False
        first, last = (int(np.abs(self.zs - z).argmin()) for z in (low, high))
        return bool(self.top_down[cell][first:last + 1].all())

    def fraction(self, mode: str) -> float:
        return float(self.grids[mode].mean())

    def save(self, path: str | Path) -> None:
        buffer = io.BytesIO()
        np.savez_compressed(buffer, xs=self.xs, ys=self.ys, zs=self.zs, grid_top_down=self.top_down,
                            meta=np.array(json.dumps({"format": FORMAT, "version": VERSION, **self.meta})),
                            **{f"grid_{mode}": grid for mode, grid in self.grids.items()})
        write_atomic(path, buffer.getvalue())


def load_map(path: str | Path = SHIPPED) -> ReachabilityMap:
    source = str(path)
    try:
        with np.load(path, allow_pickle=False) as data:
            meta = json.loads(str(data["meta"]))
            if meta.get("format") != FORMAT:
                raise InputError(source, f"not a reachability map (format should be '{FORMAT}')")
            if meta.get("version") != VERSION:
                raise InputError(source, f"map version {meta.get('version')!r} is not supported; "
                                 f"this fsa_evolve reads version {VERSION}: rebuild it with 'fsa-evolve reachability'")
            grids = {mode: data[f"grid_{mode}"].astype(bool) for mode in MODES}
            xs, ys, zs = data["xs"], data["ys"], data["zs"]
            top_down = data["grid_top_down"].astype(bool)
    except InputError:
        raise
    except FileNotFoundError:
        raise InputError(source, "no such reachability map; build one with 'fsa-evolve reachability'") from None
    except (OSError, ValueError, KeyError, json.JSONDecodeError) as exc:
        raise InputError(source, f"not a readable reachability map ({type(exc).__name__}: {exc})") from None
    for mode, grid in grids.items():
        if grid.shape != (len(xs), len(ys)):
            raise InputError(source, f"grid '{mode}' has shape {grid.shape}, not {(len(xs), len(ys))}")
    if top_down.shape != (len(xs), len(ys), len(zs)) or len(zs) < 2 or not np.all(np.diff(zs) > 0):
        raise InputError(source, f"the top-down layers have shape {top_down.shape} over heights {zs.tolist()}: "
                         f"should be {(len(xs), len(ys), len(zs))} over increasing heights")
    return ReachabilityMap(xs, ys, grids, {k: v for k, v in meta.items() if k not in ("format", "version")},
                           zs, top_down)
