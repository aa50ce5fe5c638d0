"""Evaluation on Dask distributed: the same results as serial runs, even when a worker dies
in the middle of a generation (a real LocalCluster, a real SIGKILL)."""

from __future__ import annotations

import json
import os
import signal

import pytest

from conftest import cli
from fsa_evolve.config import make_config
from fsa_evolve.engine import Engine
from fsa_evolve.executors import DaskExecutor, SerialExecutor
from fsa_evolve.fsa_io import dump_fsa
from fsa_evolve.tasks import get_task

pytestmark = pytest.mark.slow


class WorkerKillingDask(DaskExecutor):
    """Kills one worker process right after the jobs of the ``at``-th map are submitted,
    before their results are gathered: the results it holds are lost and must be recomputed."""

    def __init__(self, at: int) -> None:
        super().__init__(local_workers=2)
        self.at, self.calls, self.killed = at, 0, []

    def map(self, fn, items):
        self.calls += 1
        from fsa_evolve.executors import _Chunk

        futures = self.client.map(_Chunk(fn), [[x] for x in items], pure=False)
        if self.calls == self.at:
            pids = self.client.run(os.getpid)
            pid = sorted(pids.values())[0]
            os.kill(pid, signal.SIGKILL)
            self.killed.append(pid)
        return [r for part in self.client.gather(futures) for r in part]


def _run(executor) -> str:
    task = get_task("reach")
    config = make_config({"population": 30, "generations": 5, "trials": 4, "stall_generations": 100},
                         source="test", base=make_config(task.defaults, source="reach"))
    result = Engine(task, config, seed=8, executor=executor).run()
    return dump_fsa(result.best, task="reach") + json.dumps(result.history, sort_keys=True)


def test_a_worker_killed_mid_generation_changes_nothing():
    serial = _run(SerialExecutor())
    with WorkerKillingDask(at=3) as dask:
        distributed = _run(dask)
        assert dask.killed, "no worker was killed"
    assert distributed == serial


def test_the_command_line_runs_on_a_local_dask_cluster(tmp_path):
    a, b = tmp_path / "dask", tmp_path / "serial"
    cli("evolve", "--task", "grasp", "--generations", "4", "--population", "20", "--workers", "local:2",
        "--out", str(a), check=True)
    cli("evolve", "--task", "grasp", "--generations", "4", "--population", "20", "--out", str(b), check=True)
    assert (a / "best.yaml").read_text() == (b / "best.yaml").read_text()
    done = cli("swarm", "--runs", "2", "--minutes", "0.5", "--workers", "local:2", "--json", check=True)
    again = cli("swarm", "--runs", "2", "--minutes", "0.5", "--json", check=True)
    strip = ("seconds_per_run",)
    assert {k: v for k, v in json.loads(done.stdout).items() if k not in strip} == \
        {k: v for k, v in json.loads(again.stdout).items() if k not in strip}


def test_a_taken_dashboard_port_leaves_the_command_line_quiet(tmp_path):
    """Port 8787 (Dask's default HTTP port) held by another program: the local cluster takes
    another, and stderr carries no warning, so one-line errors stay one line."""
    import socket

    holder = socket.socket()
    try:
        holder.bind(("127.0.0.1", 8787))
        holder.listen(1)
    except OSError:
        pass  # already held by another program: the same case
    try:
        done = cli("evolve", "--task", "grasp", "--generations", "1", "--population", "4", "--trials", "1",
                   "--workers", "local:2", "--out", str(tmp_path / "run"), check=True)
    finally:
        holder.close()
    assert "8787" not in done.stderr and "Warning" not in done.stderr, done.stderr


def test_evolve_runs_on_an_existing_cluster_given_by_its_scheduler_address(tmp_path):
    import subprocess
    import sys
    from pathlib import Path

    from fsa_evolve.ros.processes import free_port, stop_group

    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    dask = Path(sys.executable).with_name("dask")
    scheduler = subprocess.Popen([str(dask), "scheduler", "--host", "127.0.0.1", "--port", str(port),
                                  "--no-dashboard"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                 start_new_session=True)
    worker = subprocess.Popen([str(dask), "worker", address, "--nthreads", "1", "--nworkers", "2", "--no-dashboard"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True,
                              cwd=tmp_path)
    try:  # the client waits for the scheduler, and the jobs for the workers: no sleep needed
        a, b = tmp_path / "cluster", tmp_path / "serial"
        cli("evolve", "--task", "grasp", "--generations", "3", "--population", "20", "--scheduler", address,
            "--out", str(a), check=True, timeout=180)
        cli("evolve", "--task", "grasp", "--generations", "3", "--population", "20", "--out", str(b), check=True)
        assert (a / "best.yaml").read_text() == (b / "best.yaml").read_text()
    finally:
        stop_group(worker)
        stop_group(scheduler)
