"""Coverage-guided fuzzing of the parsers with atheris (libFuzzer): bytes in, a result or one of
fsa_evolve's own one-line errors out; anything else is a crash.

    python bench/fuzz.py TARGET [libFuzzer flags]     e.g. -runs=100000 or -max_total_time=120
    python bench/fuzz.py all [--seconds 120] [--only T ...] [--json bench/results/fuzz.json]

Targets (the bytes are the whole file, as a user or a robot would hand it over):
phenome (the 512-byte Moore automata), automaton (their YAML form), fsa (skill FSA files),
config (evolution configs), checkpoint (run checkpoints), frames (the Jasmine bridge's byte
stream), upload (a robot's side of an upload: any byte stream into its firmware must leave
it holding a whole phenome that decodes), sensors (sensor CSV files). Each starts from a
corpus of real inputs (the hand-written automaton, a solution FSA, a config, a two-generation
checkpoint, a frame stream, an upload, sensor rows) and of the bounded-input cases (nesting
past the limit, a key given twice), so the fuzzer mutates real structure rather than noise. A crash prints the exception and saves the input as
``crash-*`` in the working directory; the exit status is then non-zero. ``all`` runs each
target (or those of ``--only``) in a subprocess for ``--seconds`` and tabulates runs, coverage
and crashes; with ``--json``, its rows replace those of the same targets in that file.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from functools import lru_cache
from pathlib import Path
from typing import Callable

import atheris

ROOT = Path(__file__).resolve().parents[1]
TARGETS = ("phenome", "automaton", "fsa", "config", "checkpoint", "frames", "upload", "sensors")
SCRATCH = Path(tempfile.mkdtemp(prefix="fsa_fuzz_", dir="/dev/shm" if os.path.isdir("/dev/shm") else None))

with atheris.instrument_imports(include=["fsa_evolve"]):
    from fsa_evolve.checkpoint import load_checkpoint, save_checkpoint
    from fsa_evolve.config import load_config_file, make_config
    from fsa_evolve.engine import Engine
    from fsa_evolve.errors import FsaEvolveError
    from fsa_evolve.executors import SerialExecutor
    from fsa_evolve.fsa_io import load_fsa
    from fsa_evolve.swarm.cli import _sensor_rows
    from fsa_evolve.swarm.phenome import decode, encode, read_phenome
    from fsa_evolve.swarm.station import JasmineFirmware
    from fsa_evolve.swarm.wire import FrameParser, encode_frame, upload_frames
    from fsa_evolve.tasks import get_task

START = ROOT / "config" / "swarm" / "collision_avoidance.yaml"
SOLUTION = ROOT / "bench" / "grasp_solution.yaml"
HAND = encode(read_phenome(str(START)))


@lru_cache(maxsize=1)
def real_checkpoint() -> tuple[bytes, dict, dict]:
    """(bytes, run identity, specs) of a real checkpoint: two generations of the grasp GA."""
    task = get_task("grasp")
    engine = Engine(task, make_config({"population": 10, "generations": 2, "trials": 2}, source="fuzz"), seed=1,
                    executor=SerialExecutor())
    state = engine._generation(engine.initial_state())
    path = SCRATCH / "seed-checkpoint.json"
    save_checkpoint(path, engine.identity, state)
    return path.read_bytes(), engine.identity, engine.specs


def _file(name: str, data: bytes) -> str:
    path = SCRATCH / name
    path.write_bytes(data)
    return str(path)


def fuzz_phenome(data: bytes) -> None:
    try:
        automaton = decode(data)
    except FsaEvolveError:
        return
    if encode(automaton) != data:
        raise AssertionError("a phenome that decodes does not re-encode to its bytes")


def fuzz_automaton(data: bytes) -> None:
    read_phenome(_file("a.yaml", data))


def fuzz_fsa(data: bytes) -> None:
    load_fsa(_file("f.yaml", data), get_task("grasp").library.specs)


def fuzz_config(data: bytes) -> None:
    load_config_file(_file("c.yaml", data))


def fuzz_checkpoint(data: bytes) -> None:
    _, run, specs = real_checkpoint()
    load_checkpoint(_file("checkpoint.json", data), run=run, specs=specs)


def fuzz_frames(data: bytes) -> None:
    parser = FrameParser()
    frames = parser.feed(data)
    for frame in frames:
        if encode_frame(frame.robot, frame.type, frame.payload) not in data:
            raise AssertionError("a frame came out that was not on the wire")


def fuzz_upload(data: bytes) -> None:
    robot = JasmineFirmware(1, HAND)
    for frame in FrameParser().feed(data):
        robot.handle(frame)
        decode(robot.phenome)  # a PhenomeError here would be a half or foreign phenome installed: a crash


def fuzz_sensors(data: bytes) -> None:
    for _ in _sensor_rows(_file("rows.csv", data), 6):
        pass


def seeds(target: str) -> list[bytes]:
    hand = START.read_bytes()
    solution = SOLUTION.read_bytes()
    return {
        "phenome": [HAND, b""],
        "automaton": [hand, b"states: " + b"[" * 100],
        "fsa": [solution, solution.replace(b"start:", b"start: x\nstart:", 1), b"[" * 100],
        "config": [b"population: 20\ngenerations: 5\ntrials: 3\nselection: tournament\n",
                   b"population: 1\npopulation: 2\n", b"population: " + b"{a: " * 80 + b"1" + b"}" * 80],
        "checkpoint": [real_checkpoint()[0], b"[" * 1000],
        "frames": [encode_frame(1, 1, bytes(range(12))) + encode_frame(2, 3, b"\x7e\x7d ok")],
        "upload": [b"".join(upload_frames(1, 5, bytes((1, 2, 100, 0)))), b"".join(upload_frames(1, 6, HAND))],
        "sensors": [b"1,2,3,4,5,6\n200,0,0,0,0,9\n# comment\n", b"7" * 5000],
    }[target]


def one(target: str, flags: list[str]) -> None:
    test: Callable[[bytes], None] = globals()[f"fuzz_{target}"]

    def one_input(data: bytes) -> None:
        try:
            test(data)
        except FsaEvolveError:
            pass  # the one-line error a user sees: what every malformed input should get

    corpus = SCRATCH / f"corpus-{target}"
    corpus.mkdir(exist_ok=True)
    for k, seed in enumerate(seeds(target)):
        (corpus / f"seed{k}").write_bytes(seed)
    atheris.Setup([sys.argv[0], *flags, str(corpus)], one_input)
    atheris.Fuzz()


def every(seconds: int, out: str | None, targets: list[str]) -> int:
    rows, failed = [], 0
    for target in targets:
        started = time.perf_counter()
        done = subprocess.run([sys.executable, __file__, target, f"-max_total_time={seconds}", "-print_final_stats=1"],
                              capture_output=True, text=True, cwd=tempfile.gettempdir())
        log = done.stderr
        runs = re.findall(r"stat::number_of_executed_units:\s*(\d+)", log)
        cov = re.findall(r"cov: (\d+)", log)
        crashed = done.returncode != 0
        failed += crashed
        rows.append({"target": target, "runs": int(runs[-1]) if runs else None,
                     "coverage": int(cov[-1]) if cov else None,
                     "seconds": round(time.perf_counter() - started, 1), "crash": crashed,
                     "crash_log": log[-3000:] if crashed else None})
        print(f"{target:<11} {rows[-1]['runs']:>10} runs  cov {rows[-1]['coverage']}  "
              f"{'CRASH' if crashed else 'clean'}", flush=True)
    if out:
        old = json.loads(Path(out).read_text())["targets"] if Path(out).is_file() else []
        rows = [r for r in old if r["target"] not in targets] + rows
        rows.sort(key=lambda r: TARGETS.index(r["target"]))
        Path(out).write_text(json.dumps({"seconds_per_target": seconds, "targets": rows}, indent=1) + "\n")
    return 1 if failed else 0


def main() -> int:
    if len(sys.argv) > 1 and sys.argv[1] in TARGETS:
        one(sys.argv[1], sys.argv[2:])
        return 0
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("target", choices=("all",))
    parser.add_argument("--seconds", type=int, default=120)
    parser.add_argument("--only", nargs="+", choices=TARGETS, default=list(TARGETS))
    parser.add_argument("--json", default=None)
    args = parser.parse_args()
    return every(args.seconds, args.json, args.only)


if __name__ == "__main__":
    sys.exit(main())
