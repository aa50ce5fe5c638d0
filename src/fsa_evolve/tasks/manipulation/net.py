"""The recurrent network of the ``nn_move`` skill: the paper's skill that creates a new skill,
a base motion, from evolved weights."""

from __future__ import annotations

import math

import numpy as np

# The recurrent network: 2 inputs (the object's position in the robot frame, normalised),
# 3 hidden units, 2 outputs (a base motion); every non-input unit reads every unit.
NN_INPUTS, NN_HIDDEN, NN_OUTPUTS = 2, 3, 2
NN_UNITS = NN_INPUTS + NN_HIDDEN + NN_OUTPUTS
NN_WEIGHTS = (NN_UNITS - NN_INPUTS) * NN_UNITS
NN_PARAMS = NN_WEIGHTS + (NN_UNITS - NN_INPUTS)  # weights, then one bias per non-input unit
NN_WEIGHT_RANGE = (-4.0, 4.0)
NN_INIT = 0.1  # new nets draw weights from the middle tenth of the range: [-0.4, 0.4]
NN_ITERATIONS = 20
NN_RANGE = 1.5  # metres: inputs are x / NN_RANGE and (y + NN_RANGE) / (2 NN_RANGE)
NN_MOTION = 1.5  # outputs o in (0, 1) mean a motion of (2 o - 1) NN_MOTION metres


# sigmoid(z) = (1 + tanh(z / 2)) / 2, so with v = 2 u - 1 for the non-input units one
# iteration is v <- tanh(c + M v): c = (W_in x + b) / 2 + W_h 1 / 4 and M = W_h / 4, and the
# units' start at u = 0 is v = -1. The same net, in a third of the arithmetic.
_HIDDEN_AND_OUT = NN_UNITS - NN_INPUTS
assert _HIDDEN_AND_OUT == 5, "nn_step below is written out for 5 non-input units"


def _split(values: tuple[float, ...] | np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    w = np.asarray(values, dtype=float)
    weights = w[:NN_WEIGHTS].reshape(_HIDDEN_AND_OUT, NN_UNITS)
    w_in, w_h = weights[:, :NN_INPUTS], weights[:, NN_INPUTS:]
    return 0.5 * w_in, 0.5 * w[NN_WEIGHTS:] + 0.25 * w_h.sum(axis=1), 0.25 * w_h


def nn_outputs(values: tuple[float, ...] | np.ndarray, inputs: np.ndarray) -> np.ndarray:
    """Iterate the net on fixed ``inputs`` (shape (..., 2)); return its outputs (..., 2).

    Vectorised over leading axes, so a whole grid of inputs runs in one call.
    """
    w_in, c0, m = _split(values)
    inputs = np.asarray(inputs, dtype=float)
    c = inputs @ w_in.T + c0
    v = np.full(inputs.shape[:-1] + (_HIDDEN_AND_OUT,), -1.0)
    for _ in range(NN_ITERATIONS):
        v = np.tanh(c + v @ m.T)
    return (v[..., -NN_OUTPUTS:] + 1.0) / 2.0


_NETS: dict[tuple[float, ...], tuple[list, list, list]] = {}


def nn_step(values: tuple[float, ...], x0: float, x1: float) -> tuple[float, float]:
    """``nn_outputs`` for one input, in plain floats: an FSA step calls the net once, and at
    this size numpy's per-call overhead costs more than the arithmetic (27 against 78 us)."""
    net = _NETS.get(values)
    if net is None:
        w_in, c0, m = _split(values)
        if len(_NETS) > 4096:
            _NETS.clear()
        net = _NETS[values] = (w_in.tolist(), c0.tolist(), m.tolist())
    w_in, c0, m = net
    c = [ci + r[0] * x0 + r[1] * x1 for r, ci in zip(w_in, c0)]
    r0, r1, r2, r3, r4 = m
    c_0, c_1, c_2, c_3, c_4 = c
    v0 = v1 = v2 = v3 = v4 = -1.0
    tanh = math.tanh
    for _ in range(NN_ITERATIONS):
        v0, v1, v2, v3, v4 = (
            tanh(c_0 + r0[0] * v0 + r0[1] * v1 + r0[2] * v2 + r0[3] * v3 + r0[4] * v4),
            tanh(c_1 + r1[0] * v0 + r1[1] * v1 + r1[2] * v2 + r1[3] * v3 + r1[4] * v4),
            tanh(c_2 + r2[0] * v0 + r2[1] * v1 + r2[2] * v2 + r2[3] * v3 + r2[4] * v4),
            tanh(c_3 + r3[0] * v0 + r3[1] * v1 + r3[2] * v2 + r3[3] * v3 + r3[4] * v4),
            tanh(c_4 + r4[0] * v0 + r4[1] * v1 + r4[2] * v2 + r4[3] * v3 + r4[4] * v4))
    return (v3 + 1.0) / 2.0, (v4 + 1.0) / 2.0
