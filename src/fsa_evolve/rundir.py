"""A run directory: what one evolution writes, for ``fsa-evolve evolve`` and ``fsa_evolve.api.evolve``.

``run.json`` (task, seed, full config), ``stats.jsonl`` (one line per generation),
``checkpoint.json`` (every generation, atomically), ``clock.json`` (wall seconds so far),
``best.yaml`` (the best so far, then the confirmed champion), and at the end ``summary.json``,
``fitness.png`` and ``best.png``.

A run directory has one writer: ``claimed`` holds an exclusive ``flock`` on its ``.lock`` file
(which names the holder's pid) for the run's lifetime. The kernel releases it when the process
ends, however it ends, so a killed run never leaves a stale lock behind, and a second evolve,
resume or report on the same directory is refused with one line instead of interleaving writes.
"""

from __future__ import annotations

import fcntl
import json
import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any

from fsa_evolve.atomic import write_atomic
from fsa_evolve.engine import Engine, RunResult
from fsa_evolve.errors import FsaEvolveError, InputError
from fsa_evolve.paths import slug
from fsa_evolve.tasks import Task

if TYPE_CHECKING:
    from fsa_evolve.reporters import ClockReporter


def new_run_dir(task: str, seed: int, parent: Path = Path("runs")) -> Path:
    """The first free ``runs/<task>-s<seed>-NNN``; a task path becomes its slug."""
    for n in range(1, 10_000):
        candidate = parent / f"{slug(task)}-s{seed}-{n:03d}"
        if not candidate.exists():
            return candidate
    raise FsaEvolveError(f"{parent}/ is full; name a run directory")


LOCK = ".lock"


@contextmanager
def claimed(out: Path, *, flag: str = "--out") -> Iterator[Path]:
    """``out`` (made if missing) with this process as its only writer until the block ends."""
    try:
        out.mkdir(parents=True, exist_ok=True)
        fd = os.open(out / LOCK, os.O_RDWR | os.O_CREAT, 0o644)
    except OSError as exc:
        raise InputError(str(out), f"cannot be written: {exc.strerror}") from None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 32, 0).decode(errors="replace").strip() or "unknown"
            raise InputError(str(out), f"another process (pid {holder}) is writing this run directory; "
                             f"wait for it to end, or give another {flag}") from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        yield out
    finally:
        os.close(fd)


def prepare(out: Path, *, resume: bool, hint: str = "pass --resume to continue it, or another --out") -> Path:
    """``out`` made ready: a new run never overwrites an old one; a resumed one has its checkpoint.
    Checked once before ``claimed`` (nothing is made for a run that cannot start) and once inside
    it (a run that finished in between is not overwritten)."""
    checkpoint = out / "checkpoint.json"
    if resume and not checkpoint.exists():
        raise InputError(str(out), "no checkpoint.json here to resume from")
    if not resume and (checkpoint.exists() or (out / "best.yaml").exists()):
        raise InputError(str(out), f"already holds a run; {hint}")
    out.mkdir(parents=True, exist_ok=True)
    return checkpoint


def attach(engine: Engine, out: Path, *, progress: bool) -> ClockReporter:
    """The reporters that write ``out`` (and a progress bar), added to the engine's, and ``run.json``;
    returns the run's clock."""
    from fsa_evolve.reporters import BestFsaReporter, CheckpointReporter, ClockReporter, ProgressReporter, \
        StatisticsReporter

    write_atomic(out / "run.json", json.dumps(engine.identity, indent=2) + "\n")
    reporters = [ProgressReporter(engine.config.generations)] if progress else []
    clock = ClockReporter(out / "clock.json")
    engine.reporters = [*reporters, *engine.reporters,
                        StatisticsReporter(out / "stats.jsonl"),
                        BestFsaReporter(out / "best.yaml", task=engine.task.name, seed=engine.seed,
                                        world=world_of(engine.task)),
                        CheckpointReporter(out / "checkpoint.json", engine.identity), clock]
    return clock


def world_of(task: Task) -> str | None:
    """What the task's world is (a manipulation world: calibrated by which file, or not), for provenance."""
    describe = getattr(task.make_world, "describe", None)
    return describe() if callable(describe) else None


def finish(out: Path, task: Task, result: RunResult, seconds: float, *, resumed: bool,
           seconds_before: float | None = 0.0) -> tuple[dict[str, Any], list[Path]]:
    """``summary.json`` and the pictures (a note on stderr when Graphviz cannot draw). ``seconds``
    is the run's wall time, ``seconds_before`` the part of it in processes before a resume (None:
    not known, and ``seconds`` counts the last process only)."""
    from fsa_evolve.draw import render, to_dot
    from fsa_evolve.plots import plot_fitness

    pictures = [plot_fitness(result.history, out / "fitness.png", title=f"task {task.name}")]
    try:
        pictures.append(render(to_dot(result.best, task.library.specs, title="best FSA"), out / "best.png"))
    except FsaEvolveError as exc:
        print(f"fsa-evolve: note: no drawing of the FSA: {exc}", file=sys.stderr)
    summary = {
        "task": task.name, "generations": result.generations, "evaluations": result.evaluations,
        "stop_reason": result.stop_reason, "best_fitness": result.best_fitness,
        "states": len(result.best), "confirmation": result.confirmation, "seconds": seconds, "resumed": resumed,
        "seconds_before": seconds_before,
    }
    if world_of(task) is not None:
        summary["world"] = world_of(task)
    last = result.history[-1] if result.history else {}
    if "stop_test" in last:  # the staged stop rule's last test: how sure the run is of its FSA
        summary["stop_test"] = {k: v for k, v in last["stop_test"].items() if k != "index"}
    if result.race is not None:  # how the champion was chosen among the finalists
        summary["race"] = result.race
    if result.holdout is not None:  # the champion on the run's fixed held-out scenarios
        summary["holdout"] = result.holdout
    write_atomic(out / "summary.json", json.dumps(summary, indent=2) + "\n")
    return summary, pictures
