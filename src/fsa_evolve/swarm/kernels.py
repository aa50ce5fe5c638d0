"""The arena's physics and sensing compiled with numba: one call per phase instead of a few
dozen numpy operations, so a small swarm's tick costs microseconds, and a cell grid of the
cutoff's size for the pairs, so a large one's grows with the robots.

Every function performs the arithmetic of the numpy reference in ``arena`` operation for
operation, in the same order (pairs i < j in row-major order, sums in the order bincount
and numpy's row sums take), so both give the same floats. The one exception is arctan2,
whose numpy implementation can differ from libm's by an ulp on SIMD machines: the caller
computes bearings with numpy between the two sensing kernels.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

_JIT = {"cache": True, "nogil": True, "error_model": "numpy"}
GRID_FROM = 64  # robots from which pairs are found in a cell grid rather than by trying all of them


@njit(**_JIT)
def _pairs_into(x, y, cutoff, inclusive, i_out, j_out, d_out):
    """Pairs i < j with centre distance below (``inclusive``: at most) ``cutoff``, row-major,
    written into the buffers; the count, or -1 if they are too small."""
    n = x.size
    grid = n >= GRID_FROM
    if grid:  # bodies sorted into cells of the cutoff's size, each cell in index order
        cell = cutoff * (1 + 1e-9) + 1e-12
        x0, y0 = x.min(), y.min()
        gx = int((x.max() - x0) / cell) + 1
        gy = int((y.max() - y0) / cell) + 1
        cx = np.empty(n, np.int64)
        cy = np.empty(n, np.int64)
        key = np.empty(n, np.int64)
        for k in range(n):
            cx[k] = min(int((x[k] - x0) / cell), gx - 1)
            cy[k] = min(int((y[k] - y0) / cell), gy - 1)
            key[k] = cx[k] * gy + cy[k]
        order = np.argsort(key, kind="mergesort")
        start = np.zeros(gx * gy + 1, np.int64)
        for k in range(n):
            start[key[k] + 1] += 1
        for c in range(gx * gy):
            start[c + 1] += start[c]
    found = np.empty(n, np.int64)
    square = cutoff * cutoff * (1 + 1e-6)
    count = 0
    for i in range(n):
        m = 0
        if grid:  # the later bodies of the nine cells around i's, in index order
            for a in range(max(cx[i] - 1, 0), min(cx[i] + 2, gx)):
                for b in range(max(cy[i] - 1, 0), min(cy[i] + 2, gy)):
                    c = a * gy + b
                    for s in range(start[c], start[c + 1]):
                        if order[s] > i:
                            found[m] = order[s]
                            m += 1
            found[:m].sort()
        else:
            for j in range(i + 1, n):
                found[m] = j
                m += 1
        for s in range(m):
            j = found[s]
            dx, dy = x[j] - x[i], y[j] - y[i]
            # hypot is at least the larger offset, and above the cutoff where the squares clearly
            # are: pairs skipped here are ones hypot would reject
            if abs(dx) > cutoff or abs(dy) > cutoff or dx * dx + dy * dy > square:
                continue
            d = math.hypot(dx, dy)
            if (d <= cutoff) if inclusive else (d < cutoff):
                if count == i_out.size:
                    return -1
                i_out[count], j_out[count], d_out[count] = i, j, d
                count += 1
    return count


@njit(**_JIT)
def pairs(x, y, cutoff, inclusive):
    """Pairs i < j within ``cutoff`` in row-major order and their distances (``np.hypot`` of
    x[j] - x[i], y[j] - y[i]): what the n x n distance matrix gives."""
    cap = 4 * x.size + 16
    while True:
        i_out = np.empty(cap, np.int64)
        j_out = np.empty(cap, np.int64)
        d_out = np.empty(cap)
        count = _pairs_into(x, y, cutoff, inclusive, i_out, j_out, d_out)
        if count >= 0:
            return i_out[:count].copy(), j_out[:count].copy(), d_out[:count].copy()
        cap *= 4


@njit(**_JIT)
def _resolve(x, y, xs, ys, r, width, length, slip, px, py, pr):
    """One pass of pushing overlapping bodies apart, then pillars and walls (``Arena._resolve``)."""
    n = x.size
    i, j, dij = pairs(x, y, 2 * r, False)
    sx_i = np.zeros(n)
    sx_j = np.zeros(n)
    sy_i = np.zeros(n)
    sy_j = np.zeros(n)
    for k in range(i.size):
        a, b = i[k], j[k]
        dd = max(dij[k], 1e-9)
        push = (2 * r - dd) / (2 * dd)
        qx = (x[b] - x[a]) * push
        qy = (y[b] - y[a]) * push
        sx_i[a] += qx
        sx_j[b] += qx
        sy_i[a] += qy
        sy_j[b] += qy
    nx = np.empty(n)
    ny = np.empty(n)
    for k in range(n):
        if i.size:
            ux = x[k] - sx_i[k] + sx_j[k]
            uy = y[k] - sy_i[k] + sy_j[k]
        else:
            ux, uy = x[k], y[k]
        if px.size:
            tx = 0.0
            ty = 0.0
            for p in range(px.size):
                qx = ux - px[p]
                qy = uy - py[p]
                q = max(math.hypot(qx, qy), 1e-9)
                out = max(pr[p] + r - q, 0.0) / q
                tx += qx * out
                ty += qy * out
            ux = ux + tx
            uy = uy + ty
        cx = min(max(ux, r), width - r)
        cy = min(max(uy, r), length - r)
        if cx != ux:
            cy = ys[k] + slip * (cy - ys[k])
        if cy != uy:
            cx = xs[k] + slip * (cx - xs[k])
        nx[k], ny[k] = cx, cy
    return nx, ny


@njit(**_JIT)
def move(x, y, theta, instruction, param, noise, codes, speed, turn, motion_noise, substeps, r, width, length, slip,
         px, py, pr):
    """One tick of ``Arena.step``: each robot's drive (``codes``: the MOVE, BACKWARD, TURN_LEFT and
    TURN_RIGHT instruction codes; ``speed`` and ``turn`` per substep at P = 255) with its
    motion noise, in ``substeps`` of turning, driving and resolving collisions. The new poses
    and the distance each body moved."""
    n = x.size
    v = np.empty(n)
    w = np.empty(n)
    inv = 1.0 / 255.0
    for k in range(n):
        scale = param[k] * inv
        c = instruction[k]
        v[k] = ((1.0 if c == codes[0] else 0.0) - (1.0 if c == codes[1] else 0.0)) * scale * speed \
            * (1.0 + motion_noise * noise[0, k])
        w[k] = ((1.0 if c == codes[2] else 0.0) - (1.0 if c == codes[3] else 0.0)) * scale * turn \
            * (1.0 + motion_noise * noise[1, k])
    two_pi = 2 * math.pi
    x0, y0 = x, y
    for _ in range(substeps):
        theta = (theta + w) % two_pi
        xs, ys = x, y
        x = x + v * np.cos(theta)
        y = y + v * np.sin(theta)
        x, y = _resolve(x, y, xs, ys, r, width, length, slip, px, py, pr)
    moved = np.empty(n)
    for k in range(n):
        moved[k] = math.hypot(x[k] - x0[k], y[k] - y0[k])
    return x, y, theta, moved


@njit(**_JIT)
def contacts(x, y, r, margin, keep, width, length, px, py, pr):
    """The pairs within ``keep`` (i < j, row-major) with their distances, each body's robot
    contacts and its contacts with robots, walls and pillars (``Arena.update_contacts``)."""
    n = x.size
    i, j, d = pairs(x, y, keep, True)
    robot = np.zeros(n, np.int64)
    touch = 2 * r + margin
    for k in range(i.size):
        if d[k] < touch:
            robot[i[k]] += 1
            robot[j[k]] += 1
    total = robot.copy()
    for k in range(n):
        total[k] += ((x[k] < r + margin) + (x[k] > width - r - margin) + (y[k] < r + margin)
                     + (y[k] > length - r - margin))
        for p in range(px.size):
            if math.hypot(x[k] - px[p], y[k] - py[p]) < pr[p] + r + margin:
                total[k] += 1
    return i, j, d, robot, total


@njit(inline="always", **_JIT)
def _reading(gap, inv_range):
    u = min(max(1.0 - gap * inv_range, 0.0), 1.0)
    return 255.0 * u * u


@njit(**_JIT)
def sense_geometry(x, y, theta, ci, cj, cd, r, ir_range, width, length, px, py, pr, ray_angles):
    """Wall readings (n x 6, three rays per sensor) and the surfaces each sensor may see: for
    every body within IR range of another body or a pillar, its index, the offset to the
    other's centre and the gap. Bearings come from these offsets (``np.arctan2``)."""
    n = x.size
    inv = 1.0 / ir_range
    value = np.zeros((n, 6))
    for k in range(n):
        if min(min(x[k], width - x[k]), min(y[k], length - y[k])) < ir_range + r + 1e-6:
            for s in range(6):
                best = np.inf
                for ray in range(3):
                    ang = theta[k] + ray_angles[3 * s + ray]
                    cx, cy = math.cos(ang), math.sin(ang)
                    tx = ((width - x[k]) if cx > 0 else -x[k]) / cx
                    ty = ((length - y[k]) if cy > 0 else -y[k]) / cy
                    best = min(best, min(tx, ty))
                value[k, s] = _reading(best - r, inv)
    reach = ir_range + 2 * r
    m = 0
    for k in range(cd.size):
        m += cd[k] < reach
    out = 2 * m + n * px.size
    who = np.empty(out, np.int64)
    dx = np.empty(out)
    dy = np.empty(out)
    gap = np.empty(out)
    m = 0
    for k in range(cd.size):
        if cd[k] < reach:
            a, b = ci[k], cj[k]
            who[m], dx[m], dy[m], gap[m] = a, x[b] - x[a], y[b] - y[a], cd[k] - 2 * r
            who[m + 1], dx[m + 1], dy[m + 1], gap[m + 1] = b, x[a] - x[b], y[a] - y[b], cd[k] - 2 * r
            m += 2
    for k in range(n):
        for p in range(px.size):
            qx, qy = px[p] - x[k], py[p] - y[k]
            g = math.hypot(qx, qy) - pr[p] - r
            if g < ir_range:
                who[m], dx[m], dy[m], gap[m] = k, qx, qy, g
                m += 1
    return value, who[:m], dx[:m], dy[:m], gap[:m]


@njit(**_JIT)
def sense_finish(value, who, bearing, gap, theta, ir_range, noise, sensor_noise, alive):
    """The nearest surface in each sensor's 60 degree sector, then noise, dead sensors (``alive``
    of shape n x 6, or 0 x 6 for none) and rounding to bytes."""
    inv = 1.0 / ir_range
    sixth, third = math.pi / 6, math.pi / 3
    for k in range(who.size):
        i = who[k]
        sector = int(np.floor((bearing[k] - theta[i] + sixth) / third)) % 6
        value[i, sector] = max(value[i, sector], _reading(gap[k], inv))
    n = value.shape[0]
    out = np.empty((n, 6), np.int64)
    for k in range(n):
        for s in range(6):
            v = value[k, s] + sensor_noise * noise[k, s]
            if alive.shape[0]:
                v = v * alive[k, s]
            out[k, s] = int(min(max(np.rint(v), 0.0), 255.0))
    return out


@njit(**_JIT)
def meetings(x, y, ci, cj, cd, cmin, cmax, partner):
    """Link candidates of a tick: forgets (sets to -1) each robot's last ``partner`` that is now
    farther than ``cmax``; returns the pairs (row-major) at a centre distance in [cmin, cmax]
    and how many others each robot has within ``cmax``."""
    n = x.size
    for i in range(n):
        j = partner[i]
        if j >= 0:
            a, b = min(i, j), max(i, j)
            if math.hypot(x[b] - x[a], y[b] - y[a]) > cmax:
                partner[i] = -1
    crowd = np.zeros(n, np.int64)
    m = 0
    for k in range(cd.size):
        if cd[k] <= cmax:
            crowd[ci[k]] += 1
            crowd[cj[k]] += 1
            m += cd[k] >= cmin
    a_out = np.empty(m, np.int64)
    b_out = np.empty(m, np.int64)
    m = 0
    for k in range(cd.size):
        if cmin <= cd[k] <= cmax:
            a_out[m], b_out[m] = ci[k], cj[k]
            m += 1
    return a_out, b_out, crowd

