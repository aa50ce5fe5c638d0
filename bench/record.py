"""Provenance of a committed result file: the command that made it, the commit it ran on,
when, and on what machine. Every file in bench/results/ carries these four keys."""

from __future__ import annotations

import datetime
import json
import os
import platform
import shlex
import subprocess
import sys
from pathlib import Path
from typing import Any

from fsa_evolve.atomic import write_atomic

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "bench" / "results"


def machine() -> dict:
    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    memory = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2**30
    return {"cpu": cpu, "cores": os.cpu_count(), "memory_gib": round(memory, 1), "python": platform.python_version()}


def commit() -> str:
    """The commit the work tree is at, with ``+changes`` if it differs from it (result files
    aside: a bench that writes one leaves the code that the next one measures unchanged)."""
    try:
        head = subprocess.run(["git", "rev-parse", "--short=12", "HEAD"], cwd=ROOT, capture_output=True, text=True,
                              check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no", "--", ".",
                                ":(exclude)bench/results"], cwd=ROOT,
                               capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return head + ("+changes" if dirty else "")


def provenance(argv: list[str] | None = None) -> dict[str, Any]:
    args = sys.argv if argv is None else argv
    script = os.path.relpath(os.path.abspath(args[0]), ROOT)
    return {"command": shlex.join(["python", script, *args[1:]]), "commit": commit(),
            "date": datetime.date.today().isoformat(), "machine": machine()}


def write_result(path: str | Path, data: dict[str, Any], argv: list[str] | None = None) -> Path:
    """``data`` with its provenance, as indented JSON, atomically."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(path, json.dumps({**provenance(argv), **data}, indent=1) + "\n")
    return path


def run_json(args: list[str]) -> dict[str, Any] | None:
    """``fsa-evolve ARGS --json`` as a subprocess (as a user runs it): its report, with the wall
    time as ``bench_wall_seconds``; None (its error printed) if it failed."""
    import time

    started = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "fsa_evolve", *args, "--json"], capture_output=True, text=True)
    if done.returncode != 0:
        print(done.stderr, file=sys.stderr)
        return None
    report = json.loads(done.stdout)
    report["bench_wall_seconds"] = round(time.perf_counter() - started, 1)
    return report
