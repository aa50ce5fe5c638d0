"""The recurrent net's iterations (``net.nn_step``) compiled with numba."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from fsa_evolve.tasks.manipulation.net import NN_ITERATIONS


@njit(cache=True, nogil=True, error_model="numpy")
def iterate(p: np.ndarray, x0: float, x1: float) -> tuple[float, float]:
    """The net's iterations on one input, compiled. ``p`` is ``net._split``'s w_in (5 x 2), c0 (5)
    and M (5 x 5), row-major in one array. Sums run left to right as written (numba neither
    reorders nor fuses them without fastmath) and tanh is libm's, as in Python: the same floats
    as the arithmetic written out in plain Python, in a fraction of its time."""
    c_0 = p[10] + p[0] * x0 + p[1] * x1
    c_1 = p[11] + p[2] * x0 + p[3] * x1
    c_2 = p[12] + p[4] * x0 + p[5] * x1
    c_3 = p[13] + p[6] * x0 + p[7] * x1
    c_4 = p[14] + p[8] * x0 + p[9] * x1
    v0 = v1 = v2 = v3 = v4 = -1.0
    for _ in range(NN_ITERATIONS):
        n0 = math.tanh(c_0 + p[15] * v0 + p[16] * v1 + p[17] * v2 + p[18] * v3 + p[19] * v4)
        n1 = math.tanh(c_1 + p[20] * v0 + p[21] * v1 + p[22] * v2 + p[23] * v3 + p[24] * v4)
        n2 = math.tanh(c_2 + p[25] * v0 + p[26] * v1 + p[27] * v2 + p[28] * v3 + p[29] * v4)
        n3 = math.tanh(c_3 + p[30] * v0 + p[31] * v1 + p[32] * v2 + p[33] * v3 + p[34] * v4)
        n4 = math.tanh(c_4 + p[35] * v0 + p[36] * v1 + p[37] * v2 + p[38] * v3 + p[39] * v4)
        v0, v1, v2, v3, v4 = n0, n1, n2, n3, n4
    return (v3 + 1.0) / 2.0, (v4 + 1.0) / 2.0
