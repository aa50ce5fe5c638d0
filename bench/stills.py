"""The pictures in the README that show pages in a browser: the live viewer during a run and
an evolution (docs/images/viewer.png), and a still of a Drake trial's 3-D replay
(docs/images/replay.png). Each is a real page in headless Chromium, started as the tests do.

    python bench/stills.py [viewer] [replay]
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path

from fsa_evolve.browser import chromium, wait_for
from fsa_evolve.ros.processes import param_when_set, roscore, rosrun

ROOT = Path(__file__).resolve().parents[1]

IMAGES = ROOT / "docs" / "images"


def viewer_still(tmp: Path) -> Path:
    with roscore(tmp / "ros") as env, \
            rosrun(env, tmp / "skills.log", "skill_server.py", "_task:=reach", "_seed:=2", "_delay:=0.3"), \
            rosrun(env, tmp / "executive.log", "executive.py"), \
            rosrun(env, tmp / "viewer.log", "viewer.py", "_port:=0") as viewer, chromium() as page:
        page.set_window_size(1400, 1500)
        page.get(param_when_set(env, "/viewer/url", viewer, tmp / "viewer.log"))
        wait_for(lambda: page.find_element("id", "connection").text == "live", 30, "the event stream")
        subprocess.run([sys.executable, "-m", "fsa_evolve", "evolve", "--ros", "--task", "reach", "--seed", "6",
                        "--generations", "30", "--out", str(tmp / "run")], env=env, check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        run = subprocess.Popen(["rosrun", "fsa_evolve", "run_fsa.py", str(ROOT / "config" / "fsa" / "reach.yaml")],
                               env=env, stdout=subprocess.DEVNULL, start_new_session=True)
        wait_for(lambda: len(page.find_elements("css selector", "#steps li")) >= 6, 60, "six steps")
        out = IMAGES / "viewer.png"
        page.save_screenshot(str(out))
        run.wait(timeout=120)
    return out


def replay_still(tmp: Path) -> Path:
    """Trial 0 of the shipped stack_approach FSA, 40 % into its replay."""
    env = {**os.environ, "DRAKE_ALLOW_NETWORK": "meshcat"}
    subprocess.run([sys.executable, "-m", "fsa_evolve", "validate", str(ROOT / "config" / "fsa" / "stack_approach.yaml"),
                    "--trials", "1", "--record", str(tmp)], env=env, check=True, stdout=subprocess.DEVNULL)
    with chromium() as page:
        page.set_window_size(1100, 700)
        page.get((tmp / "trial000" / "replay.html").as_uri())
        duration = wait_for(lambda: page.execute_script(
            "return typeof viewer === 'object' && viewer.animator && viewer.animator.duration"), 60, "the animation")
        page.execute_script("viewer.animator.pause(); viewer.animator.seek(arguments[0]);", 0.4 * duration)
        out = IMAGES / "replay.png"
        page.save_screenshot(str(out))
    return out


def main(argv: list[str]) -> int:
    os.environ.setdefault("DRAKE_ALLOW_NETWORK", "none")
    wanted = argv or ["viewer", "replay"]
    IMAGES.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        if "viewer" in wanted:
            print(viewer_still(Path(tmp) / "viewer"))
        if "replay" in wanted:
            print(replay_still(Path(tmp) / "replay"))
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
