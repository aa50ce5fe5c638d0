"""A Jasmine arena: differential-drive bodies, six IR proximity sensors, walls, pillars, pushing.

Each phase runs as one compiled kernel (``kernels``, numba) by default, or as numpy operations
across robots (``kernels="numpy"``, the reference the kernels match float for float). Units:
metres, seconds, radians; the arena spans x in [0, width], y in [0, length]. A body is a
disc of ``body_radius`` (a 3 x 3 cm Jasmine). Sensor k (1..6) looks along heading + 60 (k - 1) degrees and sees, within +-30 degrees, the
nearest surface: its reading is 255 (1 - gap / ir_range)^2 (0 beyond ``ir_range``, 255
touching) plus Gaussian noise, rounded and clipped to a byte. Overlaps are resolved by
moving both bodies apart equally (a robot driving into a still one pushes it), walls and
pillars do not move.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fsa_evolve.streams import Fixed, fixed_rng
from fsa_evolve.swarm.automaton import Instruction

_MOVE, _BACKWARD, _LEFT, _RIGHT = (int(i) for i in (Instruction.MOVE, Instruction.BACKWARD, Instruction.TURN_LEFT,
                                                  Instruction.TURN_RIGHT))  # plain ints: enum lookups are slow

SENSOR_ANGLES = np.deg2rad(60.0 * np.arange(6))
_RAY_ANGLES = (SENSOR_ANGLES[:, None] + np.deg2rad(np.array([-25.0, 0.0, 25.0]))[None, :]).ravel()
_NO_MASK = np.zeros((0, 6))
_CODES = np.array([_MOVE, _BACKWARD, _LEFT, _RIGHT])


@dataclass(frozen=True)
class ArenaConfig:
    width: float = 0.70
    length: float = 1.15
    body_radius: float = 0.016
    ir_range: float = 0.08  # a reading above 100 means a surface within about 3 cm
    sensor_noise: float = 3.0  # standard deviation, in reading units
    max_speed: float = 0.10  # m/s at P = 255
    max_turn: float = 3.0  # rad/s at P = 255
    motion_noise: float = 0.05  # relative speed noise per tick
    tick: float = 0.2  # s: one control tick (the automaton and the 5 Hz fitness)
    substeps: int = 2
    contact_margin: float = 0.002  # a gap below this counts as touching
    wall_slip: float = 0.3  # share of the along-wall motion a body pushing into a wall keeps (friction)
    pillars: tuple[tuple[float, float, float], ...] = ()  # (x, y, radius) fixed obstacles
    # A hardware anomaly the paper blames for its clusters: docking connectors that hook. Each
    # tick a touching pair hooks with probability hook_rate and a hooked pair comes apart with
    # probability unhook_rate; hooked bodies are held in contact. 0 (the default) turns it off.
    hook_rate: float = 0.0
    unhook_rate: float = 0.01
    # Another: each sensor of each robot is dead (reads 0 whatever it faces) with this probability.
    dead_sensors: float = 0.0

    def scaled(self, robots: int, base_robots: int = 20) -> "ArenaConfig":
        """The same density for more robots: both sides grow by sqrt(robots / base_robots)."""
        f = math.sqrt(robots / base_robots)
        return ArenaConfig(**{**self.__dict__, "width": self.width * f, "length": self.length * f})


OBSTACLE_ARENA = ArenaConfig(pillars=((0.20, 0.30, 0.04), (0.50, 0.55, 0.05), (0.22, 0.85, 0.04),
                                      (0.50, 0.95, 0.03)))


SPARSE_FROM = 64  # robots from which "auto" finds neighbours with a k-d tree instead of all pairs
NEIGHBOURS = ("auto", "dense", "tree")
KERNELS = ("compiled", "numpy")
COMPILED_PILLARS = 8  # from 8 pillars numpy sums a body's pushes pairwise; the compiled kernels do not


def _upper_pairs(x: np.ndarray, y: np.ndarray, cutoff: float, inclusive: bool
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pairs i < j of bodies whose centre distance is below ``cutoff`` (or at most, with
    ``inclusive``), in row-major order, with that distance: exactly the pairs, the order and
    the values that the dense n x n matrix of ``np.hypot`` gives, found with a k-d tree."""
    from scipy.spatial import cKDTree

    found = cKDTree(np.column_stack([x, y])).query_pairs(cutoff * (1 + 1e-9) + 1e-12, output_type="ndarray")
    i, j = found[:, 0], found[:, 1]  # i < j; a superset: the tree's own distance may differ by an ulp
    d = np.hypot(x[j] - x[i], y[j] - y[i])
    keep = d <= cutoff if inclusive else d < cutoff
    i, j, d = i[keep], j[keep], d[keep]
    order = np.lexsort((j, i))
    return i[order], j[order], d[order]


class Arena:
    """Poses of N robots and one step of physics and sensing; ``rng`` is the world's noise.

    ``kernels="compiled"`` (the default) runs each phase as a compiled kernel that finds pairs
    by trying all of them below 64 robots and in a grid of cells above; ``"numpy"`` runs numpy
    operations, with neighbours from all pairs (``neighbours="dense"``, n x n matrices) or
    from a k-d tree (``"tree"``: cost grows with the robots, not their square), ``"auto"``
    taking the tree from ``SPARSE_FROM`` robots. All give the same pairs in the same order
    and the same distances, so the same run. Hooking connectors (``hook_rate`` > 0) need the
    numpy arena's n x n pairs, and ``COMPILED_PILLARS`` or more pillars its row sums: such
    arenas run on numpy whatever ``kernels`` says (``compiled`` tells).
    ``keep``: pairs up to this centre distance are kept in ``close`` after each tick for the
    caller (links), besides those sensing needs."""

    def __init__(self, config: ArenaConfig, pose: np.ndarray, rng: np.random.Generator, *, keep: float = 0.0,
                 neighbours: str = "auto", kernels: str = "compiled") -> None:
        if neighbours not in NEIGHBOURS:
            raise ValueError(f"neighbours {neighbours!r}: one of {', '.join(NEIGHBOURS)}")
        if kernels not in KERNELS:
            raise ValueError(f"kernels {kernels!r}: one of {', '.join(KERNELS)}")
        self.c = config
        self.rng = rng
        self.x = np.array(pose[:, 0], dtype=float)
        self.y = np.array(pose[:, 1], dtype=float)
        self.theta = np.array(pose[:, 2], dtype=float)
        self.n = len(self.x)
        p = np.array(config.pillars, dtype=float).reshape(-1, 3)
        self.px, self.py, self.pr = (np.ascontiguousarray(p[:, k]) for k in range(3))
        self.contacts = np.zeros(self.n, dtype=int)  # bodies, walls and pillars touched after the last tick
        self.robot_contacts = np.zeros(self.n, dtype=int)
        self.compiled = kernels == "compiled" and config.hook_rate == 0 and len(self.px) < COMPILED_PILLARS
        self.sparse = config.hook_rate == 0 and (self.compiled or neighbours == "tree"
                                                  or (neighbours == "auto" and self.n >= SPARSE_FROM))
        if self.compiled:
            from fsa_evolve.swarm import kernels as compiled

            self._k = compiled
        self.keep = max(keep, config.ir_range + 2 * config.body_radius)
        empty = np.zeros(0, dtype=np.intp)
        # After each tick: the pairs i < j within ``keep`` (row-major order) and their distances.
        self.close: tuple[np.ndarray, np.ndarray, np.ndarray] = (empty, empty, np.zeros(0))
        if not self.sparse:
            self.dist = np.zeros((self.n, self.n))  # centre distances after the last tick
            self._upper = np.triu(np.ones((self.n, self.n), dtype=bool), 1)
            self._diag = np.eye(self.n, dtype=bool)
            self.hooked = np.zeros((self.n, self.n), dtype=bool)  # upper triangle: pairs held together
        self.alive = rng.random((self.n, 6)) >= config.dead_sensors if config.dead_sensors > 0 else None
        self._alive_f = self.alive.astype(float) if self.alive is not None else None

    @property
    def pose(self) -> np.ndarray:
        return np.stack([self.x, self.y, self.theta], axis=1)

    # --- motion ---

    def step(self, instruction: np.ndarray, param: np.ndarray) -> np.ndarray:
        """Perform each robot's instruction for one tick; returns the distance each moved."""
        c = self.c
        if c.hook_rate > 0:  # pairs touching since the last tick may hook
            touching = (self.dist < 2 * c.body_radius + c.contact_margin) & self._upper
            draw = self.rng.random((2, self.n, self.n))
            self.hooked = (self.hooked & (draw[0] >= c.unhook_rate)) | (touching & (draw[1] < c.hook_rate))
        h = c.tick / c.substeps
        if self.compiled:
            noise = self.rng.standard_normal((2, self.n))
            self.x, self.y, self.theta, moved = self._k.move(
                self.x, self.y, self.theta, np.asarray(instruction, dtype=np.int64),
                np.asarray(param, dtype=np.float64), noise, _CODES, c.max_speed * h, c.max_turn * h,
                c.motion_noise, c.substeps, c.body_radius, c.width, c.length, c.wall_slip, self.px, self.py, self.pr)
            self.update_contacts()
            return moved
        scale = param * (1.0 / 255.0)
        v = ((instruction == _MOVE) * 1.0 - (instruction == _BACKWARD)) * scale
        w = ((instruction == _LEFT) * 1.0 - (instruction == _RIGHT)) * scale
        noise = self.rng.standard_normal((2, self.n))
        v = v * (c.max_speed * h) * (1.0 + c.motion_noise * noise[0])
        w = w * (c.max_turn * h) * (1.0 + c.motion_noise * noise[1])
        x0, y0 = self.x, self.y
        x, y, theta = self.x, self.y, self.theta
        for _ in range(c.substeps):
            theta = (theta + w) % (2 * math.pi)
            xs, ys = x, y
            x = x + v * np.cos(theta)
            y = y + v * np.sin(theta)
            x, y = self._resolve(x, y, xs, ys)
        self.x, self.y, self.theta = x, y, theta
        self.update_contacts()
        return np.hypot(x - x0, y - y0)

    def _resolve(self, x: np.ndarray, y: np.ndarray, xs: np.ndarray, ys: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray]:
        """One pass of pushing overlapping bodies apart, then pillars and walls; a body pressed
        on a wall keeps only ``wall_slip`` of its motion along it (from xs, ys)."""
        r = self.c.body_radius
        if self.sparse:
            i, j, dij = _upper_pairs(x, y, 2 * r, inclusive=False)
            dxij, dyij = x[j] - x[i], y[j] - y[i]
        else:
            dx = x[None, :] - x[:, None]
            dy = y[None, :] - y[:, None]
            d = np.hypot(dx, dy)
            if self.c.hook_rate > 0:
                i, j = np.nonzero(((d < 2 * r) | self.hooked) & self._upper)
            else:
                i, j = np.nonzero((d < 2 * r) & self._upper)
            dij, dxij, dyij = d[i, j], dx[i, j], dy[i, j]
        if len(i):
            dd = np.maximum(dij, 1e-9)
            push = (2 * r - dd) / (2 * dd)
            px, py = dxij * push, dyij * push
            x = x - np.bincount(i, px, self.n) + np.bincount(j, px, self.n)
            y = y - np.bincount(i, py, self.n) + np.bincount(j, py, self.n)
        if len(self.px):
            qx = x[:, None] - self.px[None, :]
            qy = y[:, None] - self.py[None, :]
            q = np.maximum(np.hypot(qx, qy), 1e-9)
            out = np.maximum(self.pr[None, :] + r - q, 0.0) / q
            x = x + (qx * out).sum(axis=1)
            y = y + (qy * out).sum(axis=1)
        cx = np.minimum(np.maximum(x, r), self.c.width - r)
        cy = np.minimum(np.maximum(y, r), self.c.length - r)
        slip = self.c.wall_slip
        cy = np.where(cx != x, ys + slip * (cy - ys), cy)
        cx = np.where(cy != y, xs + slip * (cx - xs), cx)
        return cx, cy

    def update_contacts(self) -> None:
        """Centre distances and contact counts for the current poses (``step`` calls it; call
        it once after placing bodies by hand)."""
        c = self.c
        r, m = c.body_radius, c.contact_margin
        if self.compiled:
            i, j, d, self.robot_contacts, self.contacts = self._k.contacts(
                self.x, self.y, r, m, self.keep, c.width, c.length, self.px, self.py, self.pr)
            self.close = i, j, d
            return
        if self.sparse:
            self.close = i, j, d = _upper_pairs(self.x, self.y, self.keep, inclusive=True)
            touch = d < 2 * r + m
            self.robot_contacts = (np.bincount(i[touch], minlength=self.n) + np.bincount(j[touch], minlength=self.n))
        else:
            self.dist = np.hypot(self.x[None, :] - self.x[:, None], self.y[None, :] - self.y[:, None])
            self.dist[self._diag] = np.inf
            self.robot_contacts = (self.dist < 2 * r + m).sum(axis=1)
            i, j = np.nonzero((self.dist <= self.keep) & self._upper)
            self.close = i, j, self.dist[i, j]
        walls = ((self.x < r + m) * 1 + (self.x > c.width - r - m) + (self.y < r + m)
                 + (self.y > c.length - r - m))
        self.contacts = self.robot_contacts + walls
        if len(self.px):
            q = np.hypot(self.x[:, None] - self.px[None, :], self.y[:, None] - self.py[None, :])
            self.contacts = self.contacts + (q < self.pr[None, :] + r + m).sum(axis=1)

    def distances(self, i: np.ndarray, j: np.ndarray) -> np.ndarray:
        """Centre distances of bodies i[k] and j[k] after the last tick (the values all pairs give)."""
        if not self.sparse:
            return self.dist[i, j]
        a, b = np.minimum(i, j), np.maximum(i, j)
        return np.hypot(self.x[b] - self.x[a], self.y[b] - self.y[a])

    # --- sensing ---

    def _reading(self, gap: np.ndarray) -> np.ndarray:
        u = np.minimum(np.maximum(1.0 - gap * (1.0 / self.c.ir_range), 0.0), 1.0)
        return 255.0 * u * u

    def sense(self) -> np.ndarray:
        """N x 6 sensor bytes (h1..h6) for the current poses."""
        c = self.c
        r = c.body_radius
        if self.compiled:
            value, who, dx, dy, gap = self._k.sense_geometry(self.x, self.y, self.theta, *self.close, r, c.ir_range,
                                                             c.width, c.length, self.px, self.py, self.pr, _RAY_ANGLES)
            noise = self.rng.standard_normal(value.shape)
            alive = self._alive_f if self.alive is not None else _NO_MASK
            return self._k.sense_finish(value, who, np.arctan2(dy, dx), gap, self.theta, c.ir_range, noise,
                                        c.sensor_noise, alive)
        # walls: three rays per sensor cone, nearest hit (a ray never starts on a wall: bodies keep r off it).
        # A ray is never shorter than the distance to the nearest wall, so a body farther than the
        # IR range (and a micrometre, against rounding) from every wall reads exactly 0 from walls.
        near = np.minimum(np.minimum(self.x, c.width - self.x), np.minimum(self.y, c.length - self.y)) \
            < c.ir_range + r + 1e-6
        value = np.zeros((self.n, 6))
        if near.any():
            ang = self.theta[near, None] + _RAY_ANGLES[None, :]
            cx, cy = np.cos(ang), np.sin(ang)
            x, y = self.x[near, None], self.y[near, None]
            with np.errstate(divide="ignore"):
                tx = np.where(cx > 0, c.width - x, -x) / cx
                ty = np.where(cy > 0, c.length - y, -y) / cy
            wall_gap = np.minimum(tx, ty).reshape(-1, 6, 3).min(axis=2) - r
            value[near] = self._reading(wall_gap)
        # other robots and pillars: the nearest surface inside each sensor's sector
        reach = c.ir_range + 2 * r
        if self.sparse:  # both ways round: i sees j and j sees i (the readings' order does not matter)
            a, b, d = self.close
            near = d < reach
            a, b, d = a[near], b[near], d[near]
            i, j, dij = np.concatenate([a, b]), np.concatenate([b, a]), np.concatenate([d, d])
        else:
            i, j = np.nonzero(self.dist < reach)
            dij = self.dist[i, j]
        if len(i):
            self._disc_readings(value, i, self.x[j] - self.x[i], self.y[j] - self.y[i], dij - 2 * r)
        if len(self.px):
            qx = self.px[None, :] - self.x[:, None]
            qy = self.py[None, :] - self.y[:, None]
            gap = np.hypot(qx, qy) - self.pr[None, :] - r
            i, k = np.nonzero(gap < c.ir_range)
            if len(i):
                self._disc_readings(value, i, qx[i, k], qy[i, k], gap[i, k])
        value += c.sensor_noise * self.rng.standard_normal(value.shape)
        if self.alive is not None:
            value *= self.alive
        return np.minimum(np.maximum(np.rint(value), 0), 255).astype(np.int64)

    def _disc_readings(self, value: np.ndarray, i: np.ndarray, dx: np.ndarray, dy: np.ndarray,
                       gap: np.ndarray) -> None:
        bearing = np.arctan2(dy, dx) - self.theta[i]
        sector = np.floor((bearing + math.pi / 6) / (math.pi / 3)).astype(int) % 6
        np.maximum.at(value, (i, sector), self._reading(gap))


def random_poses(config: ArenaConfig, n: int, rng: np.random.Generator, min_gap: float = 0.01,
                 attempts: int = 10_000) -> np.ndarray:
    """N non-overlapping poses with random headings, clear of walls and pillars. Placed bodies
    are kept in cells of the clearance's size, so a candidate is checked against the bodies of
    its own and the eight cells around it only (the same test as against all of them)."""
    r = config.body_radius
    clear = 2 * r + min_gap
    poses: list[tuple[float, float, float]] = []
    cells: dict[tuple[int, int], list[tuple[float, float]]] = {}
    for _ in range(attempts):
        if len(poses) == n:
            break
        x = r + (config.width - 2 * r) * rng.random()
        y = r + (config.length - 2 * r) * rng.random()
        theta = 2 * math.pi * rng.random()
        cx, cy = int(x // clear), int(y // clear)
        if any(math.hypot(x - px, y - py) < clear for i in (cx - 1, cx, cx + 1) for j in (cy - 1, cy, cy + 1)
               for px, py in cells.get((i, j), ())):
            continue
        if any(math.hypot(x - px, y - py) < pr + r + min_gap for px, py, pr in config.pillars):
            continue
        poses.append((x, y, theta))
        cells.setdefault((cx, cy), []).append((x, y))
    if len(poses) < n:
        raise ValueError(f"cannot place {n} robots in a {config.width} x {config.length} m arena")
    return np.array(poses)


def warm_kernels() -> None:
    """Compile (or load from numba's cache) the arena's kernels for the types it passes, so a
    first run, node or test does not wait for the compiler (``make deps`` calls it)."""
    from fsa_evolve.swarm import kernels

    rng = fixed_rng(Fixed.KERNEL_WARMUP)
    arena = Arena(OBSTACLE_ARENA, random_poses(OBSTACLE_ARENA, 2, rng), rng)
    arena.step(np.array([_MOVE, _LEFT]), np.array([100, 100]))
    arena.sense()
    kernels.meetings(arena.x, arena.y, *arena.close, 0.02, 0.1, np.full(2, -1, np.int64))
