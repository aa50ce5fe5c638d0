"""The staged stop rule's statistics: when a run may say its FSA reached the target.

A generation's best that reaches the target fitness is re-tested on fresh scenarios in stages
(``STAGES``: 100, then 300, then 1,000 in all). At each stage an exact one-sided binomial
test asks whether its success rate is above ``floor`` = target success - ``MARGIN``; it passes
when the test's p-value is at most ``ALPHA`` / stages (and its mean fitness holds the target),
and gives up once its observed rate is below the floor. By the union bound, an FSA whose
true rate is at the floor or below passes with a chance under ``ALPHA``;
``pass_probability`` gives that chance exactly, for any true rate.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

STAGES = (100, 300, 1000)
MARGIN = 0.02
ALPHA = 0.05


def p_value(successes: int, trials: int, floor: float) -> float:
    """P(``successes`` or more of ``trials`` | success rate ``floor``): the one-sided exact test."""
    from scipy.stats import binom

    return float(binom.sf(successes - 1, trials, floor))


def verdict(successes: int, trials: int, floor: float, level: float) -> str:
    """``"pass"``, ``"fail"`` (the rate is below the floor: stop testing) or ``"more"``."""
    if p_value(successes, trials, floor) <= level:
        return "pass"
    return "fail" if successes < floor * trials else "more"


def pass_probability(rate: float, floor: float, stages: Sequence[int] = STAGES, alpha: float = ALPHA) -> float:
    """The exact chance that an FSA of true success ``rate`` passes the stages (success counts
    alone: the mean-fitness condition can only lower it)."""
    from scipy.stats import binom

    level = alpha / len(stages)
    alive = np.zeros(1)
    alive[0] = 1.0  # alive[k]: P(still testing with k successes so far)
    done, passed = 0, 0.0
    for n in stages:
        step = binom.pmf(np.arange(n - done + 1), n - done, rate)
        after = np.convolve(alive, step)  # successes after this stage
        for k in range(len(after)):
            v = verdict(k, n, floor, level)
            if v == "pass":
                passed += after[k]
            if v != "more":
                after[k] = 0.0
        alive, done = after, n
    return float(passed)
