"""Reporters hooked into the engine: progress bar, statistics file, best FSA file, checkpoints, clock.

Each writes only through atomic writes or appends that a resume rewrites, so a run killed
at any point leaves files that agree with its last checkpoint.
"""

from __future__ import annotations

import json
import sys
import threading
import time
from pathlib import Path
from typing import Any, TextIO

from tqdm import tqdm

from fsa_evolve.atomic import named, write_atomic
from fsa_evolve.checkpoint import RunState, save_checkpoint
from fsa_evolve.engine import RunResult
from fsa_evolve.fsa_io import save_fsa
from fsa_evolve.genome import from_data, genome_to_fsa


class BaseReporter:
    def on_start(self, state: RunState) -> None:
        pass

    def on_generation(self, stats: dict[str, Any], state: RunState) -> None:
        pass

    def on_checkpoint(self, state: RunState) -> None:
        pass

    def on_finished(self, result: RunResult) -> None:
        pass


class StopWhenInterrupted(BaseReporter):
    """Ends the run after a checkpoint (which is kept) once ``interrupted`` is set: an interrupt
    noted by a signal handler whose KeyboardInterrupt Python dropped (raised in a finalizer)."""

    def __init__(self, interrupted: threading.Event) -> None:
        self.interrupted = interrupted

    def on_checkpoint(self, state: RunState) -> None:
        if self.interrupted.is_set():
            raise KeyboardInterrupt


class ProgressReporter(BaseReporter):
    """A tqdm bar on a terminal; a line every ``every`` generations elsewhere (logs, CI)."""

    def __init__(self, total: int, *, stream: TextIO = sys.stderr, every: int = 10) -> None:
        self.total = total
        self.stream = stream
        self.every = every
        self.bar: tqdm | None = None

    def on_start(self, state: RunState) -> None:
        if self.stream.isatty():
            self.bar = tqdm(total=self.total, initial=len(state.history), unit="gen",
                            file=self.stream, dynamic_ncols=True, desc="evolve")

    def on_generation(self, stats: dict[str, Any], state: RunState) -> None:
        text = (f"best {stats['best']:.3f} ({stats['best_success_rate']:.0%} of trials), "
                f"mean {stats['mean']:.3f}, {stats['best_size']} states")
        if self.bar is not None:
            self.bar.set_postfix_str(text, refresh=False)
            self.bar.update(1)
        elif stats["generation"] % self.every == 0:
            print(f"generation {stats['generation']}/{self.total}: {text}", file=self.stream, flush=True)

    def on_finished(self, result: RunResult) -> None:
        if self.bar is not None:
            self.bar.close()


class StatisticsReporter(BaseReporter):
    """One JSON object per generation in ``path``; rewritten from the checkpoint on resume."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)

    def on_start(self, state: RunState) -> None:
        write_atomic(self.path, "".join(json.dumps(row) + "\n" for row in state.history))

    def on_generation(self, stats: dict[str, Any], state: RunState) -> None:
        try:
            with self.path.open("a", encoding="utf-8") as handle:
                handle.write(json.dumps(stats) + "\n")
        except OSError as exc:  # a full disk names no file
            raise named(exc, self.path) from None


class BestFsaReporter(BaseReporter):
    """The best FSA so far, as a parameter file; at the end, the confirmed champion."""

    def __init__(self, path: str | Path, *, task: str, seed: int, world: str | None = None) -> None:
        self.path = Path(path)
        self.task = task
        self.seed = seed
        self.world = world  # what the task's world is, if it says (calibrated or not)
        self._written: tuple[int, float] | None = None

    def _provenance(self, **extra: Any) -> dict[str, Any]:
        return {"task": self.task, "seed": self.seed, **({"world": self.world} if self.world else {}), **extra}

    def on_generation(self, stats: dict[str, Any], state: RunState) -> None:
        best = state.best
        if best is None or self._written == (best.generation, best.fitness):
            return
        self._written = (best.generation, best.fitness)
        save_fsa(self.path, genome_to_fsa(from_data(best.genome)), task=self.task,
                 provenance=self._provenance(generation=best.generation, fitness=best.fitness,
                                             final=False))

    def on_finished(self, result: RunResult) -> None:
        confirmation = result.confirmation
        save_fsa(self.path, result.best, task=self.task, provenance=self._provenance(
            generation=result.generations - 1, fitness=result.best_fitness, final=True,
            stop_reason=result.stop_reason,
            confirmed_success_rate=confirmation["success_rate"],
            confirmed_trials=confirmation["trials"],
        ))


class CheckpointReporter(BaseReporter):
    def __init__(self, path: str | Path, run: dict[str, Any]) -> None:
        self.path = Path(path)
        self.run = run

    def on_checkpoint(self, state: RunState) -> None:
        save_checkpoint(self.path, self.run, state)


class ClockReporter(BaseReporter):
    """Wall seconds of the run so far, in ``path`` beside each checkpoint, so that a resumed run
    counts the time of the processes before it (to within the generation a kill interrupts)."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.before: float | None = 0.0  # seconds of earlier processes; None: not known
        self.started = time.perf_counter()

    def on_start(self, state: RunState) -> None:
        self.started = time.perf_counter()
        if state.generation >= 0:  # resumed: the clock of the run so far, if it kept one
            try:
                self.before = float(json.loads(self.path.read_text(encoding="utf-8"))["seconds"])
            except (OSError, ValueError, KeyError, TypeError):
                self.before = None

    def seconds(self) -> float:
        """Wall seconds since the run began (or since this process did, when the earlier time is unknown)."""
        return (self.before or 0.0) + time.perf_counter() - self.started

    def on_checkpoint(self, state: RunState) -> None:
        write_atomic(self.path, json.dumps({"generation": state.generation, "seconds": self.seconds()}) + "\n")
