"""The swarm paper's experiments: many on-line evolution runs, their statistics with 95 % intervals,
the paper's figures (mean fitness of all and of the unclustered robots; arena snapshots) and
the comparison of two settings (e.g. no reduction against plausibility checks).

Run r of an experiment with seed S is ``run_swarm(..., seed=S, run=r)``: the same numbers
whatever the number of workers. Intervals are percentile bootstraps over runs (robots of one
run are not independent: clones share their automaton), resampled with ``(S, 9)``.
"""

from __future__ import annotations

import io
import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

from fsa_evolve.atomic import write_atomic
from fsa_evolve.executors import Executor, stream
from fsa_evolve.streams import Stream, make_rng
from fsa_evolve.swarm.onboard import SwarmConfig, SwarmRun, run_swarm
from fsa_evolve.swarm.phenome import decode, dump_yaml

BOOTSTRAP = 10_000
HEADLINE = ("unclustered_positive_fitness", "collision_avoidance", "clustered")
FACTS = HEADLINE + ("positive_fitness_all", "collision_avoidance_all", "mean_fitness",
                    "mean_fitness_unclustered", "distinct_phenomes", "mean_phenome_bytes", "peak_ram")


@dataclass(frozen=True)
class RunJob:
    start: bytes
    config: SwarmConfig
    seed: int
    run: int
    keep: bool  # return the whole record (run 0: snapshots and per-robot series)


def snapshot_minutes(minutes: float) -> tuple[float, ...]:
    """The paper's 0, 13 and 25 minutes, scaled to the run's length."""
    return (0.0, round(minutes * 13 / 25, 3), float(minutes))


def run_job(job: RunJob) -> dict[str, Any]:
    t0 = time.perf_counter()
    record = run_swarm(job.start, job.config, job.seed, job.run, snapshot_minutes=snapshot_minutes(job.config.minutes))
    seconds = time.perf_counter() - t0
    free = ~record.clustered
    fit = record.fitness.astype(float)
    with np.errstate(invalid="ignore"):
        free_mean = np.where(free.any(axis=1), (fit * free).sum(axis=1) / np.maximum(free.sum(axis=1), 1), np.nan)
    out = {
        "facts": {**record.end_facts(), "seconds": seconds},
        "times": record.times,
        "mean_fitness": fit.mean(axis=1),
        "mean_fitness_unclustered": free_mean,
        "clustered": record.clustered.mean(axis=1),
    }
    if job.keep:
        out["record"] = record
    return out


def bootstrap_ci(values: Sequence[float], rng: np.random.Generator, n: int = BOOTSTRAP) -> tuple[float, float]:
    v = np.asarray(values, dtype=float)
    if len(v) < 2:
        return float(v.mean()), float(v.mean())
    means = v[rng.integers(len(v), size=(n, len(v)))].mean(axis=1)
    return float(np.quantile(means, 0.025)), float(np.quantile(means, 0.975))


def summarise(facts: Sequence[dict[str, Any]], seed: int) -> dict[str, Any]:
    rng = make_rng(seed, Stream.SWARM_BOOTSTRAP)
    out: dict[str, Any] = {"runs": len(facts), "robots": facts[0]["robots"] if facts else 0}
    for key in FACTS:
        values = [f[key] for f in facts]
        out[key] = float(np.mean(values))
        out[f"{key}_ci95"] = list(bootstrap_ci(values, rng))
    out["seconds_per_run"] = float(np.mean([f["seconds"] for f in facts]))
    return out


def compare(a: Sequence[dict[str, Any]], b: Sequence[dict[str, Any]], seed: int) -> dict[str, Any]:
    """b minus a for each headline fact, with a bootstrap interval of the difference of means."""
    rng = make_rng(seed, Stream.SWARM_BOOTSTRAP, 1)
    out = {}
    for key in HEADLINE:
        va = np.array([f[key] for f in a], dtype=float)
        vb = np.array([f[key] for f in b], dtype=float)
        da = va[rng.integers(len(va), size=(BOOTSTRAP, len(va)))].mean(axis=1)
        db = vb[rng.integers(len(vb), size=(BOOTSTRAP, len(vb)))].mean(axis=1)
        diff = db - da
        out[key] = {"difference": float(vb.mean() - va.mean()),
                    "ci95": [float(np.quantile(diff, 0.025)), float(np.quantile(diff, 0.975))]}
    return out


@dataclass
class Experiment:
    config: SwarmConfig
    seed: int
    facts: list[dict[str, Any]]
    times: np.ndarray
    mean_fitness: np.ndarray  # runs x samples
    mean_fitness_unclustered: np.ndarray
    clustered: np.ndarray
    first: SwarmRun

    def summary(self) -> dict[str, Any]:
        return {**summarise(self.facts, self.seed), "seed": self.seed, "minutes": self.config.minutes,
                "reduction": self.config.reduction, "halving": self.config.halving,
                "hook_rate": self.config.arena.hook_rate, "dead_sensors": self.config.arena.dead_sensors}


def run_experiment(start: bytes, config: SwarmConfig, *, seed: int, runs: int, executor: Executor,
                   progress: Callable[[int, int], None] | None = None) -> Experiment:
    jobs = [RunJob(start, config, seed, r, keep=(r == 0)) for r in range(runs)]
    results: list[dict[str, Any]] = []
    for result in stream(executor, run_job, jobs):
        results.append(result)
        if progress is not None:
            progress(len(results), runs)
    return Experiment(config, seed, [r["facts"] for r in results], results[0]["times"],
                      np.stack([r["mean_fitness"] for r in results]),
                      np.stack([r["mean_fitness_unclustered"] for r in results]),
                      np.stack([r["clustered"] for r in results]), results[0]["record"])


# --- files and figures ---------------------------------------------------------------------------


def write_experiment(exp: Experiment, out: Path, start: bytes) -> dict[str, Path]:
    """swarm.json, series.npz, fitness.png, arena-MM.png (run 0) and run 0's final automata."""
    from fsa_evolve.swarm.plots import plot_arena, plot_swarm_fitness

    out.mkdir(parents=True, exist_ok=True)
    summary = exp.summary()
    doc = {"summary": summary, "runs": exp.facts, "start": start.hex()}
    write_atomic(out / "swarm.json", json.dumps(doc, indent=1) + "\n")
    first = exp.first
    buffer = io.BytesIO()
    np.savez_compressed(buffer, times=exp.times, mean_fitness=exp.mean_fitness,
                        mean_fitness_unclustered=exp.mean_fitness_unclustered, clustered=exp.clustered,
                        run0_x=first.x, run0_y=first.y, run0_theta=first.theta, run0_fitness=first.fitness,
                        run0_size=first.size, run0_instruction=first.instruction, run0_clustered=first.clustered)
    write_atomic(out / "series.npz", buffer.getvalue())
    files = {"summary": out / "swarm.json", "series": out / "series.npz",
             "fitness": plot_swarm_fitness(exp, out / "fitness.png")}
    for minute, poses in sorted(first.snapshots.items()):
        sample = int(round(minute * 60 / first.config.sample_period))
        clustered = first.clustered[min(sample, len(first.clustered) - 1)]
        files[f"arena-{minute:g}"] = plot_arena(first.config.arena, poses, clustered,
                                                out / f"arena-{minute:05.1f}min.png", title=f"run 0 at {minute:g} min")
    final = out / "final"
    counts: dict[bytes, int] = {}
    for p in first.phenomes:
        counts[p] = counts.get(p, 0) + 1
    for rank, (p, n) in enumerate(sorted(counts.items(), key=lambda kv: -kv[1])):
        write_atomic(final / f"automaton-{rank + 1}.bin", p)
        write_atomic(final / f"automaton-{rank + 1}.yaml",
                     dump_yaml(decode(p), {"robots_of_run_0": n, "seed": exp.seed, "minutes": exp.config.minutes,
                                           "reduction": exp.config.reduction}))
    return files
