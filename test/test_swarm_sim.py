"""The simulated Jasmine swarm: fitness, links and cloning, RAM, clustering, the
collision-avoidance test, plausibility checks, reproducibility, offline evolution."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from fsa_evolve.executors import ProcessPoolExecutor, SerialExecutor
from fsa_evolve.swarm.arena import OBSTACLE_ARENA, ArenaConfig
from fsa_evolve.swarm.automaton import FALSE, MAX_DEPTH, TRUE, Compare, Instruction, Logic, MooreAutomaton, Op, \
    Sensor, State, Transition
from fsa_evolve.swarm.cli import DEFAULT_START
from fsa_evolve.swarm.experiment import run_experiment, summarise
from fsa_evolve.swarm.offline import OfflineConfig, evolve_offline
from fsa_evolve.swarm.onboard import EVAL_FRAME, RAM_FIXED, ShadowEvaluator, Swarm, SwarmConfig, SwarmError, \
    calc_fitness_coll_avoid, collision_avoidance, eval_stack, move_reachable, plausible, ram_need, run_swarm, \
    virtual_check
from fsa_evolve.swarm.phenome import encode, read_phenome
from fsa_evolve.swarm.station import SimulatedStation

START = encode(read_phenome(str(DEFAULT_START)))
QUIET = dataclasses.replace(ArenaConfig(), sensor_noise=0.0, motion_noise=0.0)


def _only(instruction: int, param: int = 200, filler: int = 0) -> bytes:
    """A one-state automaton; ``filler`` false self-transitions make its phenome longer."""
    return encode(MooreAutomaton((State(1, instruction, param, tuple(Transition(FALSE, 1) for _ in range(filler))),)))


IDLE, MOVE = _only(Instruction.IDLE), _only(Instruction.MOVE)


def test_fitness_rewards_moving_and_punishes_proximity():
    config = SwarmConfig()
    f = np.zeros(3, dtype=np.int64)
    sensors = np.array([[0] * 6, [0] * 6, [0, 0, 0, 101, 0, 0]])
    out = calc_fitness_coll_avoid(f, np.array([2, 1, 2]), sensors, 0.0, 0.2, config)
    assert out.tolist() == [2, 1, 1]


def test_fitness_halves_once_each_30_s_or_five_times_as_the_c_code_does():
    def after_30s(halving: str) -> int:
        config = SwarmConfig(halving=halving)
        f = np.array([0])
        for k in range(1, 151 + 4):
            f = calc_fitness_coll_avoid(f, np.array([2]), np.zeros((1, 6)), (k - 1) * 0.2, k * 0.2, config)
        return int(f[0])

    # intent: 150 calls of +2 to 300 at t = 30 s, halved once to 150, then 4 more calls
    assert after_30s("intent") == 150 + 8
    # literal: halved on every call while int(t) % 30 == 0: at t = 0.2..0.8 (2 -> 1, then 1 each
    # time), 145 calls to 291 by 29.8 s, then 293 -> 146, 148 -> 74, 76 -> 38, 40 -> 20, 22 -> 11
    assert after_30s("literal") == 11


def test_the_swarm_the_simulated_station_and_the_bridges_shadow_run_one_tick_alike(tmp_path: Path) -> None:
    """One automaton on four robots for 40 s from the same arena: the simulated swarm (not
    evolving), the simulated base station and the ROS bridge's shadow evaluator, given the
    station's readings at the times they were taken, agree on every robot's state and fitness
    at every tick, through the fitness halving at 30 s."""
    config = SwarmConfig(robots=4, minutes=40 / 60)
    swarm = Swarm(START, config, seed=3)
    station = SimulatedStation(tmp_path / "tty", {rid: START for rid in range(1, 5)})
    try:
        station.arena = Swarm(START, config, seed=3).arena  # the same poses and the same noise to come
        shadow = ShadowEvaluator(read_phenome(str(DEFAULT_START)))
        tick, halved = swarm.config.arena.tick, False
        for k in range(1, 201):
            before = swarm.fitness.copy()
            swarm.tick(k, evolve=False)
            rows = station._step(k - 1)
            seen = [shadow.step(rid, row, k * tick) for rid, row in zip(range(1, 5), rows)]
            assert station.state == swarm.q == [shadow.state[rid] for rid in range(1, 5)], k
            fitness = swarm.fitness.tolist()
            assert [r.fitness for r in station.firmware.values()] == fitness == [f for *_, f in seen], k
            halved = halved or (k == 150 and all(f < b + 2 for f, b in zip(fitness, before.tolist())))
        assert halved, "the fitness did not halve at 30 s"
        assert max(fitness) > 0
    finally:
        station.stop()


def test_a_meeting_turns_the_less_fit_robot_into_a_clone_of_the_fitter():
    config = SwarmConfig(robots=2, minutes=0.2, arena=QUIET, mutation_period=1e9)
    poses = np.array([[0.30, 0.50, 0.0], [0.30, 0.56, 0.0]])
    still_move = _only(Instruction.MOVE, param=1)  # MOVE scores +2 a tick, IDLE +1; P=1 barely moves
    run = run_swarm([IDLE, still_move], config, seed=1, poses=poses)
    assert run.phenomes == [still_move, still_move]
    assert run.counts["clones"] == 1


def test_a_link_broken_mid_transfer_installs_nothing():
    config = SwarmConfig(robots=2, minutes=0.2, arena=QUIET, mutation_period=1e9)
    poses = np.array([[0.30, 0.50, np.pi / 2], [0.30, 0.58, np.pi / 2]])
    runner = _only(Instruction.MOVE, param=255, filler=200)  # 404 bytes: 0.8 s at 500 B/s
    run = run_swarm([IDLE, runner], config, seed=1, poses=poses)
    assert run.counts["links_broken"] == 1 and run.counts["clones"] == 0
    assert run.phenomes[0] == IDLE


def test_the_ram_check_fails_exactly_when_the_budget_is_below_the_need():
    """Robot 0 (IDLE: no conditions, so no evaluator stack) receives a 404-byte phenome: it
    holds the fixed state and the whole phenome at once."""
    config = SwarmConfig(robots=2, minutes=0.2, arena=QUIET, mutation_period=1e9)
    poses = np.array([[0.30, 0.50, 0.0], [0.30, 0.56, 0.0]])
    big = _only(Instruction.MOVE, param=1, filler=200)
    need = ram_need(IDLE, receiving=big)
    assert sum(RAM_FIXED.values()) == 28 and need == 28 + 404
    with pytest.raises(SwarmError, match=f"robot 0 needed {need} bytes of RAM at t = 0.2 s; a Jasmine has {need - 1}"):
        run_swarm([IDLE, big], dataclasses.replace(config, ram_limit=need - 1), seed=1, poses=poses)
    ok = run_swarm([IDLE, big], dataclasses.replace(config, ram_limit=need), seed=1, poses=poses)
    assert ok.peak_ram.tolist() == [need, 28 + EVAL_FRAME] and ok.counts["clones"] == 1


def _nested(levels: int) -> bytes:
    """One MOVE state whose one transition nests ``levels`` ANDs deep."""
    condition = Compare(Op.GT, Sensor(1), 100)
    for _ in range(levels):
        condition = Logic(True, condition, Compare(Op.LT, Sensor(2), 50))
    return encode(MooreAutomaton((State(1, Instruction.MOVE, 200, (Transition(condition, 1),)),)))


def test_the_evaluator_stack_counts_every_level_of_the_deepest_condition():
    assert eval_stack(IDLE) == 0  # no transitions: nothing to evaluate
    assert eval_stack(_only(Instruction.MOVE, filler=3)) == EVAL_FRAME  # a leaf: one frame
    assert [eval_stack(_nested(k)) for k in (1, 2, 5)] == [2 * EVAL_FRAME, 3 * EVAL_FRAME, 6 * EVAL_FRAME]


def test_at_the_limits_a_robot_would_need_more_than_a_jasmine_has():
    """A 512-byte phenome arriving at a robot whose running phenome nests 32 levels deep:
    28 + 33 frames of 6 + 512 = 738 bytes, over the 700; the check says so."""
    nested = _nested(MAX_DEPTH)
    assert eval_stack(nested) == 33 * EVAL_FRAME
    biggest = _only(Instruction.MOVE, param=1, filler=254)
    assert len(biggest) == 512 and ram_need(nested, receiving=biggest) == 738
    assert ram_need(_only(Instruction.MOVE), mutant=biggest, plausibility=True) == 28 + 512 + 9 + 4 + EVAL_FRAME


def test_a_robot_pressed_into_a_corner_counts_as_clustered():
    config = SwarmConfig(robots=2, minutes=1.5, arena=QUIET, mutation_period=1e9)
    poses = np.array([[0.60, 1.05, np.pi / 4], [0.20, 0.40, 0.0]])
    run = run_swarm([MOVE, START], config, seed=1, poses=poses, evolve=False)
    assert run.clustered[-1].tolist() == [True, False]
    assert not run.clustered[:30].any()  # nobody is clustered before 30 s of stillness


def test_hooked_robots_stay_together_and_dead_sensors_see_nothing():
    poses = np.array([[0.30, 0.50, -np.pi / 2], [0.30, 0.532, np.pi / 2]])  # touching, facing apart
    free = run_swarm(MOVE, SwarmConfig(robots=2, minutes=0.1, arena=QUIET), seed=1, poses=poses, evolve=False)
    assert abs(free.y[-1, 1] - free.y[-1, 0]) > 0.05
    hooks = dataclasses.replace(QUIET, hook_rate=1.0, unhook_rate=0.0)
    held = run_swarm(MOVE, SwarmConfig(robots=2, minutes=0.1, arena=hooks), seed=1, poses=poses, evolve=False)
    assert abs(held.y[-1, 1] - held.y[-1, 0]) < 0.04
    from fsa_evolve.swarm.arena import Arena

    blind = Arena(dataclasses.replace(QUIET, dead_sensors=1.0), poses, np.random.default_rng(0))
    blind.update_contacts()
    seeing = Arena(QUIET, poses, np.random.default_rng(0))
    seeing.update_contacts()
    assert blind.sense().max() == 0 and seeing.sense().max() == 255


def test_the_collision_avoidance_test_tells_avoiders_from_rammers_and_sitters():
    assert collision_avoidance(START)["passed"]
    rammer = collision_avoidance(MOVE)
    assert not rammer["passed"] and rammer["touching"] > 0.05
    sitter = collision_avoidance(IDLE)
    assert not sitter["passed"] and sitter["moving"] == 0


def test_plausibility_checks_need_a_reachable_move_that_reacts_to_an_obstacle():
    hand = read_phenome(str(DEFAULT_START))
    assert plausible(hand)
    unreached_move = MooreAutomaton((State(1, 1, 9, (Transition(FALSE, 2),)), State(2, 2, 9)))
    assert not move_reachable(unreached_move)
    assert not virtual_check(MOVE)  # keeps driving into the obstacle
    reacts = MooreAutomaton((State(1, 2, 9, (Transition(Compare(Op.GT, Sensor(1), 100), 2),)),
                             State(2, 4, 9, (Transition(TRUE, 2),))))
    assert plausible(reacts)


def test_plausibility_reduction_never_installs_an_implausible_mutant():
    config = SwarmConfig(robots=6, minutes=3, mutation_period=2.0, reduction="plausibility")
    run = run_swarm(START, config, seed=3)
    from fsa_evolve.swarm.phenome import decode

    assert run.counts["mutations"] > 100 and run.counts["mutations_rejected"] > 0
    assert all(plausible(decode(p)) for p in run.phenomes)


def test_a_run_is_decided_by_its_seed():
    config = SwarmConfig(minutes=2, mutation_period=5.0)
    a, b = run_swarm(START, config, seed=5), run_swarm(START, config, seed=5)
    assert np.array_equal(a.x, b.x) and a.phenomes == b.phenomes and a.counts == b.counts
    c = run_swarm(START, config, seed=6)
    assert not np.array_equal(a.x, c.x)


@pytest.mark.slow
def test_an_experiment_gives_the_same_numbers_serial_or_parallel():
    config = SwarmConfig(minutes=1.5, mutation_period=5.0)
    serial = run_experiment(START, config, seed=2, runs=3, executor=SerialExecutor())
    with ProcessPoolExecutor(2) as pool:
        parallel = run_experiment(START, config, seed=2, runs=3, executor=pool)
    strip = [{k: v for k, v in f.items() if k != "seconds"} for f in serial.facts]
    assert strip == [{k: v for k, v in f.items() if k != "seconds"} for f in parallel.facts]
    assert np.array_equal(serial.mean_fitness, parallel.mean_fitness)
    summary = summarise(serial.facts, seed=2)
    low, high = summary["mean_fitness_ci95"]
    assert low <= summary["mean_fitness"] <= high and summary["runs"] == 3


def test_every_robot_keeps_within_a_jasmines_ram_in_a_full_swarm():
    run = run_swarm(START, SwarmConfig(minutes=3, mutation_period=3.0), seed=4)
    assert run.counts["clones"] > 0 and run.counts["mutations"] > 0
    assert 0 < run.peak_ram.max() <= 700
    assert run.size.max() <= 512


@pytest.mark.slow
def test_offline_evolution_is_reproducible_and_keeps_its_best():
    swarm = SwarmConfig(robots=8, minutes=1.0)
    config = OfflineConfig(population=6, generations=3)
    a = evolve_offline(START, config, swarm, seed=1, executor=SerialExecutor())
    with ProcessPoolExecutor(2) as pool:
        b = evolve_offline(START, config, swarm, seed=1, executor=pool)
    assert a.best == b.best and a.history == b.history
    assert len(a.history) == 3 and a.best_fitness == a.history[-1]["best"]


def test_the_fitness_figure_averages_over_a_trailing_window_and_skips_gaps():
    from fsa_evolve.swarm.plots import _moving_mean

    out = _moving_mean(np.array([[1.0, 2.0, 3.0, np.nan, 5.0]]), 2)
    assert out.tolist() == [[1.0, 1.5, 2.5, 3.0, 5.0]]


def test_a_run_records_for_its_animation_the_open_links_who_touches_and_which_automaton_runs():
    config = SwarmConfig(robots=2, minutes=0.3, arena=QUIET, mutation_period=1e9, link_rate=50.0)
    poses = np.array([[0.30, 0.50, 0.0], [0.30, 0.56, 0.0]])
    sender = _only(Instruction.MOVE, param=1, filler=200)  # 404 bytes at 50 B/s: about 8 s
    run = run_swarm([IDLE, sender], config, seed=1, poses=poses)
    assert run.counts["clones"] == 1 and run.automata == [IDLE, sender]
    open_at = [k for k, pairs in enumerate(run.links) if len(pairs)]
    assert len(open_at) in (8, 9) and open_at == list(range(open_at[0], open_at[-1] + 1))
    assert all(run.links[k].tolist() == [[1, 0]] for k in open_at)  # the fitter sends to the other
    assert run.automaton[0].tolist() == [0, 1] and run.automaton[-1].tolist() == [1, 1]
    assert run.automaton[open_at[-1]].tolist() == [0, 1]  # installed only when the transfer ends
    assert not run.touching.any()  # 6 cm apart, far from the walls
    touching = run_swarm([MOVE, MOVE], dataclasses.replace(config, minutes=0.5), seed=1, poses=poses)
    assert touching.touching[-1].all()  # driven into the wall and each other, they end touching


from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from fsa_evolve.swarm import kernels  # noqa: E402
from fsa_evolve.swarm.arena import COMPILED_PILLARS, Arena, _upper_pairs  # noqa: E402


@settings(max_examples=200, deadline=None)
@given(st.integers(2, 150), st.floats(0.005, 0.2), st.booleans(), st.integers(0, 2**32 - 1), st.booleans())
def test_the_k_d_tree_and_the_cell_grid_find_exactly_the_pairs_the_distance_matrix_gives_in_its_order(
        n, cutoff, inclusive, seed, grid):
    rng = np.random.default_rng(seed)
    xy = rng.random((n, 2)) * 0.4
    if grid:  # many equal distances, some exactly at the cutoff
        xy = np.round(xy / (cutoff / 2)) * (cutoff / 2)
    x, y = xy[:, 0], xy[:, 1]
    d = np.hypot(x[None, :] - x[:, None], y[None, :] - y[:, None])
    inside = (d <= cutoff) if inclusive else (d < cutoff)
    i, j = np.nonzero(inside & np.triu(np.ones((n, n), dtype=bool), 1))
    for a, b, dab in (_upper_pairs(x, y, cutoff, inclusive), kernels.pairs(x, y, cutoff, inclusive)):
        assert a.tolist() == i.tolist() and b.tolist() == j.tolist()
        assert np.array_equal(dab, d[i, j])


def _same_runs(a, b) -> None:
    for key in ("x", "y", "theta", "fitness", "instruction", "clustered", "touching", "automaton"):
        assert np.array_equal(getattr(a, key), getattr(b, key)), key
    assert a.phenomes == b.phenomes and a.counts == b.counts and a.counts["links"] > 0
    assert len(a.links) == len(b.links) and all(np.array_equal(p, q) for p, q in zip(a.links, b.links))


def test_a_large_swarm_runs_the_same_with_all_pairs_a_k_d_tree_or_the_compiled_cell_grid():
    base = SwarmConfig()
    config = SwarmConfig(robots=100, minutes=1.0, arena=dataclasses.replace(base.arena.scaled(100), sensor_noise=3.0))
    dense = run_swarm(START, config, seed=3, neighbours="dense", kernels="numpy")
    _same_runs(dense, run_swarm(START, config, seed=3, neighbours="tree", kernels="numpy"))
    _same_runs(dense, run_swarm(START, config, seed=3))


@pytest.mark.parametrize("arena", [dataclasses.replace(OBSTACLE_ARENA, dead_sensors=0.2), ArenaConfig()])
def test_the_compiled_kernels_run_the_swarm_the_numpy_arena_runs(arena):
    config = SwarmConfig(minutes=2.0, arena=arena, reduction="plausibility")
    _same_runs(run_swarm(START, config, seed=5, kernels="numpy"), run_swarm(START, config, seed=5))


def test_hooks_and_many_pillars_keep_the_numpy_arena():
    poses = np.array([[0.1, 0.1, 0.0], [0.2, 0.2, 0.0]])
    rng = np.random.default_rng(1)
    assert Arena(ArenaConfig(), poses, rng).compiled and not Arena(ArenaConfig(), poses, rng, kernels="numpy").compiled
    assert not Arena(dataclasses.replace(ArenaConfig(), hook_rate=0.05), poses, rng).compiled
    many = dataclasses.replace(ArenaConfig(width=3.0), pillars=tuple((0.3 * k + 0.4, 0.6, 0.02)
                                                                    for k in range(COMPILED_PILLARS)))
    assert not Arena(many, poses, rng).compiled
    assert Arena(dataclasses.replace(many, pillars=many.pillars[1:]), poses, rng).compiled
    with pytest.raises(ValueError, match="kernels 'jit'"):
        Arena(ArenaConfig(), poses, rng, kernels="jit")


def test_hooking_connectors_keep_all_pairs():
    hooks = dataclasses.replace(ArenaConfig(), hook_rate=0.05)
    poses = np.array([[0.1, 0.1, 0.0], [0.2, 0.2, 0.0]])
    assert not Arena(hooks, poses, np.random.default_rng(1), neighbours="tree").sparse
    assert Arena(ArenaConfig(), poses, np.random.default_rng(1), neighbours="tree").sparse
    with pytest.raises(ValueError, match="neighbours 'kd'"):
        Arena(ArenaConfig(), poses, np.random.default_rng(1), neighbours="kd")


@settings(max_examples=40, deadline=None)
@given(st.integers(1, 150), st.integers(0, 2**32 - 1), st.sampled_from([ArenaConfig(), OBSTACLE_ARENA]))
def test_placing_robots_by_cells_draws_the_poses_that_checking_every_body_draws(n, seed, arena):
    import math

    from fsa_evolve.swarm.arena import random_poses

    arena = arena.scaled(n) if n > 20 else arena
    rng = np.random.default_rng(seed)
    r, expected = arena.body_radius, []
    while len(expected) < n:  # the plain rejection sampling, every placed body checked
        x, y = r + (arena.width - 2 * r) * rng.random(), r + (arena.length - 2 * r) * rng.random()
        theta = 2 * math.pi * rng.random()
        if any(math.hypot(x - px, y - py) < 2 * r + 0.01 for px, py, _ in expected) or \
                any(math.hypot(x - px, y - py) < pr + r + 0.01 for px, py, pr in arena.pillars):
            continue
        expected.append((x, y, theta))
    assert np.array_equal(random_poses(arena, n, np.random.default_rng(seed)), np.array(expected))
