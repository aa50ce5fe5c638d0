"""The staged stop rule's statistics: when a run may say its FSA reached the target.

A generation's best that reaches the target fitness is re-tested on fresh scenarios in stages
(``STAGES``: 100, then 300, 1,000 and 3,000 in all). At each stage an exact one-sided binomial
test asks whether its success rate is above ``floor`` = target success - margin (the run's
``target_margin``, 0 by default: the target itself); it passes when the test's p-value is at
most the stage's level, and gives up once its observed rate is below ``give_up`` = target
success - ``MARGIN``. A run tests one candidate after
another, so the chance ``ALPHA`` is shared out over its tests as well as their stages: its
j-th test has ``ALPHA`` 6 / (pi^2 j^2) (these sum to ``ALPHA``), split evenly over the
stages. By the union bound, an FSA whose true rate is at the floor or below passes any of
a run's tests with a chance under ``ALPHA``; ``pass_probability`` gives the chance that one
test passes, exactly, for any true rate.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

STAGES = (100, 300, 1000, 3000)
MARGIN = 0.02  # how far below the target an observed rate ends a test
ALPHA = 0.05


def level(attempt: int, stages: Sequence[int] = STAGES, alpha: float = ALPHA) -> float:
    """The level of each stage of a run's ``attempt``-th test (1, 2, ...)."""
    return alpha * 6 / (math.pi ** 2 * attempt ** 2) / len(stages)


def p_value(successes: int, trials: int, floor: float) -> float:
    """P(``successes`` or more of ``trials`` | success rate ``floor``): the one-sided exact test."""
    from scipy.stats import binom

    return float(binom.sf(successes - 1, trials, floor))


def verdict(successes: int, trials: int, floor: float, level: float, give_up: float | None = None) -> str:
    """``"pass"``, ``"fail"`` (the rate is below ``give_up``, by default the floor: stop testing)
    or ``"more"``."""
    if p_value(successes, trials, floor) <= level:
        return "pass"
    return "fail" if successes < (floor if give_up is None else give_up) * trials else "more"


def pass_probability(rate: float, floor: float, attempt: int = 1, stages: Sequence[int] = STAGES,
                     alpha: float = ALPHA, give_up: float | None = None) -> float:
    """The exact chance that an FSA of true success ``rate`` passes a run's ``attempt``-th test."""
    from scipy.stats import binom

    at = level(attempt, stages, alpha)
    give_up = floor if give_up is None else give_up
    alive = np.ones(1)  # alive[k]: P(still testing with k successes so far)
    done, passed = 0, 0.0
    for n in stages:
        after = np.convolve(alive, binom.pmf(np.arange(n - done + 1), n - done, rate))  # successes after this stage
        k = np.arange(len(after))
        ok = binom.sf(k - 1, n, floor) <= at  # the verdicts of ``verdict``, for every k at once
        passed += float(after[ok].sum())
        after[ok | (k < give_up * n)] = 0.0
        alive, done = after, n
    return passed


RACE_STAGES = (100, 300, 1000)  # common fresh scenarios, in all, on which a run's finalists race


def worse(leader: Sequence[bool], other: Sequence[bool], alpha: float = ALPHA) -> bool:
    """Whether ``other`` succeeds significantly less often than ``leader`` on the same scenarios
    (an exact one-sided McNemar test on the scenarios where exactly one of them succeeded)."""
    from scipy.stats import binom

    only_leader = sum(a and not b for a, b in zip(leader, other))
    only_other = sum(b and not a for a, b in zip(leader, other))
    n = only_leader + only_other
    return n > 0 and float(binom.sf(only_leader - 1, n, 0.5)) <= alpha
