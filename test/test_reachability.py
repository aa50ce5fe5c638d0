"""Reachability maps: the shipped map reads without Drake, bad files are refused, and (with Drake)
a freshly built map agrees with direct IK and matches the model it was built from."""

from __future__ import annotations

import json

import numpy as np
import pytest

from conftest import assert_one_line_error, cli
from fsa_evolve.errors import InputError
from fsa_evolve.reachability import MODES, SHIPPED, ReachabilityMap, load_map


def test_the_shipped_map_loads_with_numpy_only() -> None:
    rmap = load_map()
    assert set(rmap.grids) == set(MODES)
    for mode in MODES:
        assert 0.05 < rmap.fraction(mode) < 0.9, mode
    assert all(rmap.meta["check"][mode]["agreement"] >= 0.98 for mode in ("push", "top_grasp", "side_grasp"))
    # Right in front of the right shoulder it reaches; two metres away it does not.
    assert rmap.reachable("top_grasp", 0.6, -0.2)
    assert not rmap.reachable("top_grasp", 2.0, 0.0)
    assert not rmap.reachable("push", 0.6, -5.0)


def test_a_map_round_trips(tmp_path) -> None:
    rmap = ReachabilityMap(np.array([0.5, 0.6]), np.array([-0.1, 0.0, 0.1]),
                           {m: np.array([[1, 0, 1], [0, 1, 0]], bool) for m in MODES}, {"step": 0.1})
    rmap.save(tmp_path / "m.npz")
    again = load_map(tmp_path / "m.npz")
    assert again.meta == {"step": 0.1}
    assert again.reachable("push", 0.52, 0.09) and not again.reachable("push", 0.6, 0.1)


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
    done = cli("reachability", "--out", str(out), "--step", "0.2", "--workers", "2", "--check", "20", check=True)
    assert "agrees with direct IK" in done.stdout
    rmap = load_map(out)
    assert rmap.grids["push"].shape == (len(rmap.xs), len(rmap.ys)) == (4, 9)
    assert rmap.meta["check"]["points"] == 20
    assert_one_line_error(cli("reachability", "--out", str(tmp_path / "m.txt")), "--out", ".npz")
    assert_one_line_error(cli("reachability", "--out", str(out), "--step", "0"), "--step", "outside")
