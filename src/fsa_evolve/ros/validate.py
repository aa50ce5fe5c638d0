"""Validation through ROS: an FSA run by the executive, its skills on the simulated PR2
through the robot's interfaces, on validation's scenarios.

Each worker is a whole robot loop of its own: a roscore on a free port, ``simulation.launch``
(the simulated robot, the ros backend's skill servers, the executive) and a driver node.
For trial ``k`` the driver resets the robot to scenario ``(seed, k)`` (``~reset``, as
``fsa-evolve validate`` draws it) and the skill server's beliefs and IK restarts, sends the
FSA file to the executive's RunFsa action, waits for the result and for the robot to come to
rest, and asks the robot's referee what happened; the task's score of the referee's world
says whether the trial succeeded. The skills' own account (what they saw, what the arm did)
comes from ``/skill_server/events``.

With ``compare``, the in-process Drake backend (``fsa_evolve.drake.validate``) runs the same
scenarios (beside the symbolic world, as it always does: each trial's ``drake`` and
``symbolic`` say whether they succeeded) and the trials whose success differs between ROS and
Drake are listed with both traces and both accounts. Its continuous world (the default) is
this loop without the transport: the same simulated robot, driven by the same skills. Push, grasp and place on the robot are physics
alone (no coin for the symbolic world's odds), so a comparison with the episodic world uses
``odds="none"`` unless told otherwise.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path
from typing import Any, Callable

from fsa_evolve.drake.robot_sim import truth_world
from fsa_evolve.drake.validate import ValidationTrial, factory
from fsa_evolve.errors import FsaEvolveError
from fsa_evolve.evaluation import wilson_interval
from fsa_evolve.executors import Executor, stream
from fsa_evolve.fsa import Episode
from fsa_evolve.ros.processes import MasterFailed, free_port, stop_group, stop_logged_under, wait_for_master
from fsa_evolve.runtime import Plan
from fsa_evolve.streams import Stream, make_rng
from fsa_evolve.tasks import Task, task_ref

STARTUP_TIMEOUT = 120.0  # seconds for a worker's roscore, nodes and driver to come up


class RosValidationFailed(FsaEvolveError):
    """A worker's robot loop did not come up or stopped answering."""


def _terminate(signum: int, frame: Any) -> None:
    raise SystemExit(128 + signum)


def _worker_trials(trials: int, workers: int) -> list[list[int]]:
    return [list(range(w, trials, workers)) for w in range(workers)]


def validate_ros(task: Task, fsa_path: str | Path, fsa: Plan, *, trials: int, seed: int, budget: int,
                 workers: int = 1, rate: float = 4.0, trial_timeout: float | None = None,
                 compare: Executor | None = None, world: str = "continuous", odds: str = "none",
                 progress: Callable[[int, int], None] | None = None) -> dict[str, Any]:
    """Run ``trials`` scenarios through ROS on ``workers`` robot loops; see the module's docstring."""
    make = factory(task)
    trial_timeout = trial_timeout or 60.0 + 30.0 * budget
    started = time.perf_counter()
    results: dict[int, dict] = {}
    # A SIGTERM ends the run as Ctrl-C does: through the finally below, which ends every process.
    previous = signal.signal(signal.SIGTERM, _terminate)
    with tempfile.TemporaryDirectory(prefix="fsa_evolve-ros-validate-") as tmp:
        loops = []
        try:
            shares = [ks for ks in _worker_trials(trials, workers) if ks]
            for w in range(len(shares)):
                loops.append(_Loop(Path(tmp) / f"worker{w}"))
                loops[-1].start(task.name, rate, budget)
            for loop, ks in zip(loops, shares):
                loop.start_driver({"fsa_path": str(Path(fsa_path).resolve()), "trials": ks, "seed": seed,
                                   "budget": budget, "trial_timeout": trial_timeout})
            deadline = time.monotonic() + STARTUP_TIMEOUT + (trial_timeout + 90.0) * -(-trials // max(1, len(loops)))
            while len(results) < trials:
                if time.monotonic() > deadline:
                    raise RosValidationFailed(f"validate --backend ros: {trials - len(results)} of {trials} trials "
                                              "had no result in time (a driver stopped answering)")
                for loop in loops:
                    for line in loop.new_results():
                        results[line["trial"]] = line
                    loop.check()
                if progress is not None:
                    progress(len(results), trials)
                time.sleep(0.2)
        finally:
            for loop in loops:
                loop.stop()
            signal.signal(signal.SIGTERM, previous)
    per_trial = []
    for k in range(trials):
        r = results[k]
        scenario = make.make_scenario(make_rng(seed, Stream.VALIDATE, k, 0))
        episode = Episode(r["outcome"], r["steps"], tuple(tuple(s.split(":", 1)) for s in r["trace"]), {})
        fitness, success = task.score(truth_world(scenario, make.config, r["referee"]), episode) \
            if r["referee"] is not None else (float("nan"), False)
        per_trial.append({**r, "success": bool(success), "fitness": float(fitness),
                          "robot": list(scenario.robot),
                          "objects": {t.name: [t.kind, round(t.x, 4), round(t.y, 4)] for t in scenario.things}})
    successes = sum(r["success"] for r in per_trial)
    report: dict[str, Any] = {
        "backend": "ros", "task": task.name, "seed": seed, "budget": budget, "rate": rate, "workers": workers,
        "trials": trials, "successes": successes, "success_rate": successes / trials,
        "success_rate_ci95": list(wilson_interval(successes, trials)),
        "outcomes": dict(sorted(Counter(r["outcome"] for r in per_trial).items())),
        "mean_steps": sum(r["steps"] for r in per_trial) / trials,
        "trial_wall_seconds": sorted(round(r["wall_seconds"], 2) for r in per_trial),
        "per_trial": per_trial,
    }
    report["ros_wall_seconds"] = round(time.perf_counter() - started, 2)
    if compare is not None:
        report.update(_compare(task, fsa, per_trial, seed=seed, budget=budget, executor=compare, world=world,
                               odds=odds))
    report["wall_seconds"] = round(time.perf_counter() - started, 2)
    return report


def _compare(task: Task, fsa: Plan, per_trial: list[dict], *, seed: int, budget: int, executor: Executor,
             world: str, odds: str) -> dict[str, Any]:
    started = time.perf_counter()
    job = ValidationTrial(task_ref(task), fsa, seed, budget, odds=odds, world=world)
    drake = list(stream(executor, job, [r["trial"] for r in per_trial]))
    n = len(per_trial)
    successes = sum(d["drake"]["success"] for d in drake)
    symbolic = sum(d["symbolic"]["success"] for d in drake)
    disagreements = []
    for r, d in zip(per_trial, drake):
        r["drake"], r["symbolic"] = d["drake"]["success"], d["symbolic"]["success"]  # the same scenario, in-process
        if r["success"] != d["drake"]["success"]:
            disagreements.append({"trial": r["trial"], "robot": r["robot"], "objects": r["objects"],
                                  "ros": r["success"], "drake": d["drake"]["success"],
                                  "ros_trace": r["trace"], "drake_trace": d["drake"]["trace"],
                                  "ros_events": r["events"], "drake_physics": d["drake"]["physics"],
                                  "ros_reason": r["reason"], "ros_referee": r["referee"]})
    return {"drake_world": world, **({"drake_odds": odds} if world == "episodic" else {}),
            "drake_successes": successes, "drake_success_rate": successes / n,
            "drake_success_rate_ci95": list(wilson_interval(successes, n)),
            "drake_outcomes": dict(sorted(Counter(d["drake"]["outcome"] for d in drake).items())),
            "drake_trial_wall_seconds": sorted(round(d["wall_seconds"], 2) for d in drake),
            "drake_wall_seconds": round(time.perf_counter() - started, 2),
            "symbolic_successes": symbolic, "symbolic_success_rate": symbolic / n,
            "symbolic_success_rate_ci95": list(wilson_interval(symbolic, n)),
            "disagreements": disagreements}


class _Loop:
    """One worker's roscore, simulation.launch and driver, each in a process group of its own."""

    def __init__(self, home: Path) -> None:
        home.mkdir(parents=True)
        self.home = home
        self.port = free_port()
        self.env = {**os.environ, "ROS_MASTER_URI": f"http://127.0.0.1:{self.port}", "ROS_IP": "127.0.0.1",
                    "ROS_HOME": str(home), "ROS_LOG_DIR": str(home / "log"), "DRAKE_ALLOW_NETWORK": "none"}
        self.env.pop("ROS_HOSTNAME", None)
        self.procs: list[subprocess.Popen] = []
        self.results = home / "results.jsonl"
        self._read = 0

    def start(self, task: str, rate: float, budget: int) -> None:
        self._spawn("roscore", ["roscore", "-p", str(self.port)])
        try:
            wait_for_master(self.env["ROS_MASTER_URI"], STARTUP_TIMEOUT, self.procs[0], self.home / "roscore.out")
        except MasterFailed as exc:
            raise RosValidationFailed(f"validate --backend ros: a worker's {exc}") from None
        # No robot_state_publisher: nothing here draws the robot, and the skills' tf listener
        # would hear every link 50 times a second.
        self._spawn("launch", ["roslaunch", "fsa_evolve", "simulation.launch", f"task:={task}", f"rate:={rate}",
                               f"budget:={budget}", "robot_state_publisher:=false"])

    def _spawn(self, name: str, argv: list[str]) -> None:
        with open(self.home / f"{name}.out", "ab") as out:
            self.procs.append(subprocess.Popen(argv, env=self.env, stdout=out, stderr=subprocess.STDOUT,
                                               stdin=subprocess.DEVNULL, start_new_session=True))

    def start_driver(self, job: dict) -> None:
        spec = self.home / "job.json"
        spec.write_text(json.dumps(job))
        self._spawn("driver", [sys.executable, "-c", "import sys; from fsa_evolve.ros.validate import driver_main; "
                               "sys.exit(driver_main())", str(spec), str(self.results)])

    def new_results(self) -> list[dict]:
        if not self.results.exists():
            return []
        text = self.results.read_text()
        lines = text[: text.rfind("\n") + 1].splitlines()  # whole lines only: the driver may be writing
        done = [json.loads(line) for line in lines[self._read:] if line.strip()]
        self._read = len(lines)
        return done

    def check(self) -> None:
        for proc, name in zip(self.procs, ("roscore", "launch", "driver")):
            if proc.poll() is not None and not (name == "driver" and proc.returncode == 0):
                out = (self.home / f"{name}.out").read_text(errors="replace").strip().splitlines()
                said = [line for line in out if "rror" in line or "xception" in line] or out or ["no output"]
                last = said[-1].strip()
                raise RosValidationFailed(f"validate --backend ros: the {name} of a worker exited with status "
                                          f"{proc.returncode}: {last[:300]}")

    def stop(self) -> None:
        for proc in reversed(self.procs):
            stop_group(proc)
        stop_logged_under(self.env["ROS_LOG_DIR"])


def driver_main() -> int:
    """A worker's driver node: run the job file's trials, one JSON line each to the results file."""
    import rospy
    from std_msgs.msg import String

    from fsa_evolve.msg import RunFsaAction, RunFsaGoal
    from fsa_evolve.ros.goals import ENDED, SILENT, GoalClient
    from fsa_evolve.srv import Referee, ResetWorld

    spec, out = sys.argv[1], Path(sys.argv[2])
    job = json.loads(Path(spec).read_text())
    rospy.init_node("validate_driver", anonymous=True, disable_signals=True)
    events: list[str] = []
    rospy.Subscriber("/skill_server/events", String, lambda msg: events.append(msg.data), queue_size=1000)
    for name in ("/sim_robot/reset", "/sim_robot/referee", "/skill_server/reset"):
        rospy.wait_for_service(name, timeout=STARTUP_TIMEOUT)
    reset_robot = rospy.ServiceProxy("/sim_robot/reset", ResetWorld)
    referee = rospy.ServiceProxy("/sim_robot/referee", Referee)
    reset_skills = rospy.ServiceProxy("/skill_server/reset", ResetWorld)
    client = GoalClient("/executive/run", RunFsaAction, silence=30.0)  # a dead executive ends the worker
    if not client.wait_for_server(STARTUP_TIMEOUT):
        print("validate driver: no /executive/run", file=sys.stderr)
        return 1
    for k in job["trials"]:
        started = time.perf_counter()
        reset_robot(job["seed"], k)
        reset_skills(job["seed"], k)
        events.clear()
        goal = client.send(RunFsaGoal(fsa_path=job["fsa_path"], budget=job["budget"]))
        waited = client.wait(goal, job["trial_timeout"])
        result = client.outcome(goal)[1] if waited == ENDED else None
        if result is not None:
            outcome, steps, reason, trace = result.outcome, result.steps, result.reason, list(result.trace)
        elif waited == SILENT:
            print("validate driver: the executive stopped answering", file=sys.stderr)
            return 1
        else:
            client.cancel(goal, 30.0)
            outcome, steps, reason, trace = "aborted", 0, f"no result within {job['trial_timeout']} s", []
        report = None
        deadline = time.monotonic() + 60.0
        while time.monotonic() < deadline:
            report = json.loads(referee().report)
            if not report["moving"]:
                break
            time.sleep(0.05)
        line = {"trial": k, "outcome": outcome, "steps": steps, "reason": reason, "trace": trace,
                "referee": report, "events": list(events), "wall_seconds": time.perf_counter() - started}
        with open(out, "a") as f:
            f.write(json.dumps(line) + "\n")
    return 0
