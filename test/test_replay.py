"""3-D replays of recorded Drake trials: made by validate --record with Drake's Meshcat, opened
from the file system in a real headless Chromium."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from fsa_evolve.browser import chromium, severe_errors, wait_for
from conftest import cli
from fsa_evolve.drake.replay import FPS, clips_in

ROOT = Path(__file__).resolve().parents[1]
REACH = ROOT / "test" / "data" / "reach_three_states.yaml"  # an evolved reach FSA: detect, nn_move, push


def test_record_writes_a_replay_that_a_browser_opens_from_a_file_with_the_animation(tmp_path: Path) -> None:
    out = tmp_path / "rec"
    cli("validate", str(REACH), "--trials", "1", "--record", str(out), check=True,
        env={"DRAKE_ALLOW_NETWORK": "meshcat"})
    trial = out / "trial000"
    clips = clips_in(trial)
    # detect and nn_move run no simulation: the push of step 3 is the one clip
    assert [c.name for c in clips] == ["step03_push.clip.npz"] and (trial / "step03_push.png").is_file()
    with np.load(clips[0]) as clip:
        frames, geometries = clip["poses"].shape[:2]
        moved = np.abs(clip["poses"][-1] - clip["poses"][0]).max(axis=(1, 2))
        assert geometries == 12 and (moved > 0.01).sum() >= 8  # the arm's links and the pushed object move
        assert np.allclose(np.diff(clip["times"])[:-1], 1 / FPS)
    html = (trial / "replay.html").read_text()
    report = json.loads((out / "validation.json").read_text())["per_trial"][0]
    assert f"<title>trial 0: {report['drake_outcome']} after " in html
    with chromium() as page:
        page.get((trial / "replay.html").as_uri())
        duration = wait_for(lambda: page.execute_script(
            "return typeof viewer === 'object' && viewer.animator && viewer.animator.duration"), 60, "the animation")
        assert abs(duration - (frames - 1) / FPS) < 1.5 / FPS  # every frame of the clip is in the animation
        assert not severe_errors(page)


def test_without_meshcat_record_says_so_and_keeps_the_strips(tmp_path: Path) -> None:
    out = tmp_path / "rec"
    done = cli("validate", str(REACH), "--trials", "1", "--record", str(out), check=True,
               env={"DRAKE_ALLOW_NETWORK": "none"})
    assert "PNG strips only, no 3-D replays: DRAKE_ALLOW_NETWORK=none refuses Meshcat" in done.stderr
    assert (out / "trial000" / "step03_push.png").is_file() and not (out / "trial000" / "replay.html").exists()
