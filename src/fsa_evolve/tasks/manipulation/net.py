"""The recurrent network of the ``nn_move`` skill: the paper's skill that creates a new skill,
a base motion, from evolved weights."""

from __future__ import annotations

from typing import Callable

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
assert _HIDDEN_AND_OUT == 5, "netkernel.iterate is written out for 5 non-input units"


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


_NETS: dict[tuple[float, ...], np.ndarray] = {}
_ITERATE: Callable[[np.ndarray, float, float], tuple[float, float]] | None = None


def packed(values: tuple[float, ...] | np.ndarray) -> np.ndarray:
    """``_split``'s arrays in the one array ``netkernel.iterate`` reads."""
    w_in, c0, m = _split(values)
    return np.concatenate([w_in.ravel(), c0, m.ravel()])


def nn_step(values: tuple[float, ...], x0: float, x1: float) -> tuple[float, float]:
    """``nn_outputs`` for one input: an FSA step calls the net once, and at this size numpy's
    per-call overhead costs far more than the arithmetic, so the iterations are compiled
    (``netkernel``, imported on the first step: a process that never steps a net never loads
    numba)."""
    global _ITERATE
    net = _NETS.get(values)
    if net is None:
        if len(_NETS) > 4096:
            _NETS.clear()
        net = _NETS[values] = packed(values)
    if _ITERATE is None:
        from fsa_evolve.tasks.manipulation.netkernel import iterate

        _ITERATE = iterate
    return _ITERATE(net, float(x0), float(x1))
