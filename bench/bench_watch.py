"""What watching costs: the live viewer's latency (an executive's step to the page's drawing,
in headless Chromium), a Drake trial's 3-D replay (time to write, size) and a swarm run's
animation (time to draw, size). Writes bench/results/watch.json.

    python bench/bench_watch.py [--steps-delay 0.05]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from record import RESULTS, write_result

from fsa_evolve.browser import chromium, wait_for
from fsa_evolve.ros.processes import param_when_set, roscore, rosrun

ROOT = Path(__file__).resolve().parents[1]

# Records, for each step the page lists, the wall-clock time (ms since the epoch) it appeared.
WATCH = """
window.shown = [];
new MutationObserver((records) => {
  const now = performance.timeOrigin + performance.now();
  for (const r of records) for (const n of r.addedNodes) window.shown.push(now);
}).observe(document.getElementById('steps'), {childList: true});
"""


def viewer_latency(tmp: Path, delay: float, runs: int) -> dict:
    """Run the shipped reach FSA ``runs`` times through the executive with ``delay`` s per skill;
    per step, the page's time minus the transition's stamp (one machine, one clock)."""
    latencies: list[float] = []
    steps = 0
    with roscore(tmp / "ros") as env, \
            rosrun(env, tmp / "skills.log", "skill_server.py", "_task:=reach", "_seed:=5", f"_delay:={delay}"), \
            rosrun(env, tmp / "executive.log", "executive.py"), \
            rosrun(env, tmp / "viewer.log", "viewer.py", "_port:=0") as viewer, chromium() as page:
        page.get(param_when_set(env, "/viewer/url", viewer, tmp / "viewer.log"))
        wait_for(lambda: page.find_element("id", "connection").text == "live", 30, "the event stream")
        page.execute_script(WATCH)
        for k in range(runs):
            page.execute_script("window.shown = [];")
            subprocess.run(["rosrun", "fsa_evolve", "run_fsa.py", str(ROOT / "config" / "fsa" / "reach.yaml")],
                           env=env, stdout=subprocess.DEVNULL, timeout=300, start_new_session=True)  # any outcome
            wait_for(lambda: page.find_element("id", "run-number").text == str(k + 1)
                     and page.find_element("id", "run-outcome").text, 30, f"the outcome of run {k + 1}")
            stamps = page.execute_script("return run.steps.map((s) => s.stamp * 1000)")
            shown = page.execute_script("return window.shown")
            assert len(shown) == len(stamps), (len(shown), len(stamps))
            latencies += [s - t for s, t in zip(shown, stamps)]
            steps += len(stamps)
    values = np.array(latencies)
    return {"skill_delay_s": delay, "runs": runs, "steps": steps, "timed_steps": len(values),
            "latency_ms_median": round(float(np.median(values)), 1),
            "latency_ms_p95": round(float(np.percentile(values, 95)), 1),
            "latency_ms_max": round(float(values.max()), 1)}


def replay_cost(tmp: Path) -> dict:
    env = {**os.environ, "DRAKE_ALLOW_NETWORK": "meshcat"}
    fsa = ROOT / "config" / "fsa" / "stack_approach.yaml"
    started = time.perf_counter()
    subprocess.run([sys.executable, "-m", "fsa_evolve", "validate", str(fsa), "--trials", "1", "--record",
                    str(tmp / "with")], env=env, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    recorded = time.perf_counter() - started
    started = time.perf_counter()
    subprocess.run([sys.executable, "-m", "fsa_evolve", "validate", str(fsa), "--trials", "1"], env=env, check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    plain = time.perf_counter() - started
    from fsa_evolve.drake.replay import FPS, clips_in

    trial = tmp / "with" / "trial000"
    clips = clips_in(trial)
    frames = sum(len(np.load(c)["times"]) for c in clips)
    return {"fsa": "config/fsa/stack_approach.yaml", "trial": 0, "clips": len(clips), "frames": frames,
            "animation_s": round(frames / FPS, 1), "html_mb": round((trial / "replay.html").stat().st_size / 1e6, 2),
            "validate_record_s": round(recorded, 1), "validate_plain_s": round(plain, 1)}


def animation_cost(tmp: Path) -> dict:
    out = tmp / "swarm"
    started = time.perf_counter()
    subprocess.run([sys.executable, "-m", "fsa_evolve", "swarm", "--runs", "1", "--out", str(out)], check=True,
                   stdout=subprocess.DEVNULL)
    plain = time.perf_counter() - started
    started = time.perf_counter()
    subprocess.run([sys.executable, "-m", "fsa_evolve", "swarm", "--runs", "1", "--out", str(out), "--animate"],
                   check=True, stdout=subprocess.DEVNULL)
    animated = time.perf_counter() - started
    from PIL import Image

    with Image.open(out / "run0.gif") as gif:
        frames = gif.n_frames
    return {"robots": 20, "minutes": 25, "speed": 60, "frames": frames,
            "gif_mb": round((out / "run0.gif").stat().st_size / 1e6, 2),
            "swarm_s": round(plain, 1), "swarm_animate_s": round(animated, 1)}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps-delay", type=float, default=0.05, help="seconds each symbolic skill takes")
    parser.add_argument("--runs", type=int, default=20, help="runs of the reach FSA watched")
    args = parser.parse_args()
    os.environ.setdefault("DRAKE_ALLOW_NETWORK", "none")
    with tempfile.TemporaryDirectory() as tmp:
        data = {"viewer": viewer_latency(Path(tmp) / "viewer", args.steps_delay, args.runs),
                "replay": replay_cost(Path(tmp) / "replay"),
                "animation": animation_cost(Path(tmp) / "anim")}
    print(data)
    write_result(RESULTS / "watch.json", data)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
