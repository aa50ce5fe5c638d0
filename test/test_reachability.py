"""Reachability maps: the shipped map reads without Drake, bad files are refused, and (with Drake)
a freshly built map agrees with direct IK and matches the model it was built from."""

from __future__ import annotations

import json

import numpy as np
import pytest

from conftest import assert_one_line_error, cli
from fsa_evolve.errors import InputError
from fsa_evolve.reachability import MODES, SHIPPED, TOP_DOWN_HEIGHTS, ReachabilityMap, load_map


def test_the_shipped_map_loads_with_numpy_only() -> None:
    rmap = load_map()
    assert set(rmap.grids) == set(MODES)
    for mode in MODES:
        assert 0.05 < rmap.fraction(mode) < 0.9, mode
    assert all(rmap.meta["check"][mode]["agreement"] >= 0.98 for mode in ("push", "top_grasp", "side_grasp"))
    assert rmap.meta["check"]["top_down"]["agreement"] >= 0.95
    assert rmap.meta["check"]["top_down"]["false_reachable"] <= 0.02
    # Right in front of the right shoulder it reaches; two metres away it does not.
    assert rmap.reachable("top_grasp", 0.6, -0.2)
    assert not rmap.reachable("top_grasp", 2.0, 0.0)
    assert not rmap.reachable("push", 0.6, -5.0)
    assert rmap.zs.tolist() == list(TOP_DOWN_HEIGHTS) and rmap.top_down.shape == (len(rmap.xs), len(rmap.ys), 7)
    assert rmap.reachable_down(0.6, -0.2, TOP_DOWN_HEIGHTS[0], TOP_DOWN_HEIGHTS[-1])
    # The arm reaches less far the higher it has to hold the tool.
    layers = rmap.top_down.mean(axis=(0, 1))
    assert layers[0] > layers[-1] > 0.02


def small_map(top_down: np.ndarray | None = None) -> ReachabilityMap:
    zs = np.array([0.8, 0.9, 1.0])
    if top_down is None:
        top_down = np.zeros((2, 3, 3), bool)
        top_down[0, 0] = [True, True, False]  # (0.5, -0.1): up to 0.9 m
    return ReachabilityMap(np.array([0.5, 0.6]), np.array([-0.1, 0.0, 0.1]),
                           {m: np.array([[1, 0, 1], [0, 1, 0]], bool) for m in MODES}, {"step": 0.1}, zs, top_down)


def test_a_map_round_trips(tmp_path) -> None:
    small_map().save(tmp_path / "m.npz")
    again = load_map(tmp_path / "m.npz")
    assert again.meta == {"step": 0.1}
    assert again.reachable("push", 0.52, 0.09) and not again.reachable("push", 0.6, 0.1)
    assert np.array_equal(again.top_down, small_map().top_down) and again.zs.tolist() == [0.8, 0.9, 1.0]


def test_top_down_reach_needs_every_layer_the_span_passes() -> None:
    rmap = small_map()  # (0.5, -0.1) reaches 0.8 and 0.9, not 1.0
    assert rmap.reachable_down(0.5, -0.1, 0.8) and rmap.reachable_down(0.5, -0.1, 0.8, 0.9)
    assert rmap.reachable_down(0.5, -0.1, 0.84, 0.94)  # nearest layers 0.8 and 0.9
    assert not rmap.reachable_down(0.5, -0.1, 0.96)  # nearest layer 1.0
    assert not rmap.reachable_down(0.5, -0.1, 0.8, 1.0)
    assert rmap.reachable_down(0.5, -0.1, 0.76) and not rmap.reachable_down(0.5, -0.1, 0.74)  # half a layer below
    assert not rmap.reachable_down(0.5, -0.1, 0.9, 0.8)  # an empty span
    assert rmap.reachable_down(0.54, -0.1, 0.8) and not rmap.reachable_down(0.56, -0.1, 0.8)  # the nearest cell
    assert not rmap.reachable_down(0.9, -0.1, 0.8)  # off the grid


def test_a_version_1_map_is_refused_with_how_to_rebuild(tmp_path) -> None:
    path = tmp_path / "old.npz"
    np.savez(path, xs=np.zeros(2), ys=np.zeros(2),
             meta=np.array(json.dumps({"format": "fsa_evolve.reachability", "version": 1})))
    with pytest.raises(InputError, match="version 1 is not supported.*rebuild it with 'fsa-evolve reachability'"):
        load_map(path)


def test_layers_of_the_wrong_shape_are_refused(tmp_path) -> None:
    small_map(np.zeros((2, 3, 2), bool)).save(tmp_path / "m.npz")
    with pytest.raises(InputError, match="top-down layers have shape"):
        load_map(tmp_path / "m.npz")


@pytest.mark.parametrize("content, message", [
    (b"not a map at all", "not a readable reachability map"),
    (None, "no such reachability map"),
])
def test_a_bad_map_file_is_refused(tmp_path, content, message) -> None:
    path = tmp_path / "bad.npz"
    if content is not None:
        path.write_bytes(content)
    with pytest.raises(InputError, match=message):
        load_map(path)


def test_a_map_of_another_format_is_refused(tmp_path) -> None:
    path = tmp_path / "other.npz"
    np.savez(path, xs=np.zeros(2), ys=np.zeros(2), meta=np.array(json.dumps({"format": "x"})))
    with pytest.raises(InputError, match="not a reachability map"):
        load_map(path)


def test_the_shipped_map_was_built_from_the_shipped_model() -> None:
    pytest.importorskip("pydrake")
    from fsa_evolve.drake.reachability import model_digest

    assert load_map(SHIPPED).meta["model_sha256"] == model_digest(), \
        "the PR2 model changed: rebuild the map with 'fsa-evolve reachability --out " \
        "src/fsa_evolve/data/pr2_reachability.npz --workers 2'"


def test_the_reachability_command_builds_and_checks_a_coarse_map(tmp_path) -> None:
    pytest.importorskip("pydrake")
    out = tmp_path / "coarse.npz"
    done = cli("reachability", "--out", str(out), "--step", "0.4", "--workers", "2", "--check", "6", check=True)
    assert "agrees with direct IK" in done.stdout
    rmap = load_map(out)
    assert rmap.grids["push"].shape == (len(rmap.xs), len(rmap.ys)) == (2, 5)
    assert rmap.top_down.shape == (2, 5, len(TOP_DOWN_HEIGHTS)) and rmap.top_down.any()
    assert rmap.meta["check"]["points"] == 6 and "top_down" in rmap.meta["check"]
    # The layers built alone onto a map equal those of the full build (how the shipped map got them).
    from fsa_evolve.drake.reachability import build_map
    from fsa_evolve.executors import SerialExecutor

    again = build_map(executor=SerialExecutor(), step=0.4, base=rmap)
    assert np.array_equal(again.top_down, rmap.top_down) and again.grids is rmap.grids
    assert_one_line_error(cli("reachability", "--out", str(tmp_path / "m.txt")), "--out", ".npz")
    assert_one_line_error(cli("reachability", "--out", str(out), "--step", "0"), "--step", "outside")


def _binomial_quantile(n: int, p: float, q: float) -> int:
    """The smallest k with P(X <= k) >= q for X ~ Binomial(n, p)."""
    from math import comb

    total = 0.0
    for k in range(n + 1):
        total += comb(n, k) * p**k * (1 - p) ** (n - k)
        if total >= q:
            return k
    return n


@pytest.mark.slow
def test_the_shipped_map_agrees_with_direct_ik_on_fresh_points() -> None:
    """The agreement the README states (98 % or more in every mode) recomputed, not read from
    the map: 50 points the map never saw (seed 7; the build used the grid, its stored check
    seed 1), four lookups each against direct IK. A map that agreed on 98 % would show more
    disagreements than allowed here with a chance under 1 %; one agreeing on 90 % would pass
    with a chance under 0.4 %."""
    pytest.importorskip("pydrake")
    from fsa_evolve.drake.reachability import check_map
    from fsa_evolve.executors import make_executor

    points = 50
    with make_executor(2) as executor:
        report = check_map(load_map(SHIPPED), executor=executor, points=points, seed=7)
    lookups = points * (len(MODES) + 1)
    disagreements = round(sum((1 - report[mode]["agreement"]) * points for mode in (*MODES, "top_down")))
    allowed = _binomial_quantile(lookups, 0.02, 0.99)
    assert allowed == 9
    assert disagreements <= allowed, report
    print(f"{disagreements} of {lookups} lookups disagree with direct IK")
    # the bound has teeth: a 90 % map exceeds it almost surely
    from math import comb
    assert sum(comb(lookups, k) * 0.1**k * 0.9 ** (lookups - k) for k in range(allowed + 1)) < 0.004
