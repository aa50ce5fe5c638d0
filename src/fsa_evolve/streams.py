"""Every random stream, in one place: what each one seeds, and the key it is drawn from.

All randomness comes from ``SeedSequence(seed, spawn_key=(stream, ...))``: the user's one
seed, then a stream number from ``Stream`` and the indices that pick one draw of it (a
generation, a trial, a robot). So two uses of randomness never share numbers, a job's numbers
are fixed before it is dispatched, and any number of workers gives the same bits. The
numbers are part of every result ever published: never renumber one, only add.
"""

from __future__ import annotations

from enum import IntEnum

import numpy as np


class Stream(IntEnum):
    """Streams under the seed of a run, a command or a node (the first spawn key)."""

    SELECTION = 0  # the GA's parent selection, in the main process: (0,), carried by checkpoints
    EVOLVE = 1  # scenarios of the GA's evaluations: (1, generation, trial), common to a generation
    EVALUATE = 2  # 'fsa-evolve evaluate' and report's re-tests: (2, trial), disjoint from evolution's
    CONFIRM = 3  # re-test of a generation's best that reached the target: (3, generation, trial)
    FINAL = 4  # the end-of-run re-test of the finalists: (4, trial)
    VARIATION = 5  # breeding one child: (5, generation, index)
    VALIDATE = 6  # 'fsa-evolve validate': (6, trial, 0 scenario | 1 skills | 2 Drake IK restarts)
    SWARM = 7  # one on-line swarm run: (7, run), spawned into the arena's and each robot's streams
    SWARM_TEST = 8  # the collision-avoidance test of a swarm automaton: (8, start)
    SWARM_BOOTSTRAP = 9  # confidence intervals of swarm experiments: (9,) and (9, 1)
    SWARM_OFFLINE_EVALUATE = 10  # 'fsa-evolve swarm-offline' evaluations: (10, generation, index)
    SWARM_OFFLINE_BREED = 11  # 'fsa-evolve swarm-offline' selection and variation: (11,)
    SKILL_SERVER = 12  # a skill server's world: (12, 0 scenario | 1 skills | 2 Drake IK restarts)
    HOLDOUT = 13  # the fixed held-out scenarios on which a run re-tests its best so far: (13, trial)
    # 'fsa-evolve calibrate': (14, sample, 0 state | 1 the robot's events | 2 IK | 3 skills |
    # 4 a held-out first attempt in the calibrated world | 5 a held-out retry there)
    CALIBRATE = 14


class MapStream(IntEnum):
    """Streams under the seed of a reachability map (``fsa-evolve reachability``), not a run's.

    The IK restarts of grid cell (i, j): ``(mode, i, j)`` for the three modes, and
    ``(LAYERS + layer, i, j)`` for each top-down height; held-out checks ``(CHECK, point, mode)``
    with mode 99 for the top-down query."""

    PUSH = 0
    TOP_GRASP = 1
    SIDE_GRASP = 2
    LAYERS = 3  # the first of one stream per top-down layer
    CHECK = 99


class Fixed(IntEnum):
    """Streams under no seed of a user's: draws a result must not vary with, drawn from
    ``SeedSequence(stream)`` (``fixed_rng``)."""

    PATH_RESTARTS = 0  # the IK restarts of a straight-line path (``drake.physics.cartesian_path``)
    CORNER_RESTARTS = 1  # the quick IK restarts of a path's corners (``drake.physics.corners_reachable``)
    KERNEL_WARMUP = 2  # the poses of the two robots that compile the swarm's kernels (``warm_kernels``)
    MEMO = 3  # none: the evaluation memo's Generator, whose state is a saved one's before each use


def seed_sequence(seed: int, *key: int) -> np.random.SeedSequence:
    """``SeedSequence(seed, spawn_key=key)``: for a stream spawned further (a swarm run's arena
    and robots)."""
    return np.random.SeedSequence(seed, spawn_key=tuple(int(k) for k in key))


def make_rng(seed: int | np.random.SeedSequence, *key: int) -> np.random.Generator:
    """The Generator of ``SeedSequence(seed, spawn_key=key)``, or of a spawned ``SeedSequence``.
    With no key, the seed's root stream: ``numpy.random.default_rng(seed)``'s numbers."""
    if isinstance(seed, np.random.SeedSequence):
        return np.random.Generator(np.random.PCG64(seed))
    return np.random.Generator(np.random.PCG64(seed_sequence(seed, *key)))


def resumed_rng(state: dict) -> np.random.Generator:
    """A Generator that goes on from a saved ``bit_generator.state`` (a checkpoint's stream,
    a memo's); ValueError, TypeError or KeyError if ``state`` is not a PCG64 state."""
    rng = np.random.Generator(np.random.PCG64())
    rng.bit_generator.state = state
    return rng


def fixed_rng(stream: Fixed) -> np.random.Generator:
    """The Generator of a ``Fixed`` stream (the same numbers in every run)."""
    return make_rng(int(stream))
