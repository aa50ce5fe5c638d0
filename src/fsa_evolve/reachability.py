"""Reachability maps: where the PR2's arm can push or grasp an object, relative to its base.

The map is built in Drake (``fsa_evolve.drake.reachability``) and read here, with numpy
only, by the symbolic simulator: its "reachable" comes from IK on the robot model, not from
a guessed radius. A map is a versioned ``.npz``: one boolean grid over (x, y) of the
object's centre in the base frame per mode, and the settings it was built with.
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
VERSION = 1
MODES = ("push", "top_grasp", "side_grasp")
# Beside this module, not via importlib.resources: under catkin, the package 'fsa_evolve' is a
# relay in the devel space whose own directory holds none of the package's data.
SHIPPED = Path(__file__).resolve().parent / "data" / "pr2_reachability.npz"


@dataclass(frozen=True)
class ReachabilityMap:
    xs: np.ndarray  # cell centres along x (forward), metres
    ys: np.ndarray  # cell centres along y (left), metres
    grids: dict[str, np.ndarray]  # mode -> bool[len(xs), len(ys)]
    meta: dict[str, Any]

    def reachable(self, mode: str, x: float, y: float) -> bool:
        """Whether the object at (x, y) in the base frame can be pushed / grasped (nearest cell)."""
        grid = self.grids[mode]
        i = int(round((x - self.xs[0]) / (self.xs[1] - self.xs[0])))
        j = int(round((y - self.ys[0]) / (self.ys[1] - self.ys[0])))
        if not (0 <= i < len(self.xs) and 0 <= j < len(self.ys)):
            return False
        return bool(grid[i, j])

    def fraction(self, mode: str) -> float:
        return float(self.grids[mode].mean())

    def save(self, path: str | Path) -> None:
        buffer = io.BytesIO()
        np.savez_compressed(buffer, xs=self.xs, ys=self.ys,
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
                                 f"this fsa_evolve reads version {VERSION}")
            grids = {mode: data[f"grid_{mode}"].astype(bool) for mode in MODES}
            xs, ys = data["xs"], data["ys"]
    except InputError:
        raise
    except FileNotFoundError:
        raise InputError(source, "no such reachability map; build one with 'fsa-evolve reachability'") from None
    except (OSError, ValueError, KeyError, json.JSONDecodeError) as exc:
        raise InputError(source, f"not a readable reachability map ({type(exc).__name__}: {exc})") from None
    for mode, grid in grids.items():
        if grid.shape != (len(xs), len(ys)):
            raise InputError(source, f"grid '{mode}' has shape {grid.shape}, not {(len(xs), len(ys))}")
    return ReachabilityMap(xs, ys, grids, {k: v for k, v in meta.items() if k not in ("format", "version")})
