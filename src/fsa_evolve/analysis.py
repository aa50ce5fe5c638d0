"""``fsa-evolve report``: the figures and tables of a set of runs (one or more tasks, many seeds).

For each run directory it reads ``run.json``, ``summary.json`` and ``stats.jsonl``, re-tests
``best.yaml`` on fresh symbolic scenarios and, when asked, validates it in Drake (or reads
the ``validation.json`` that ``fsa-evolve validate --record`` left there). It writes, per
task, the best-so-far fitness over generations across seeds (mean, and the band from the
best to the worst seed), the best FSA drawn, and a Markdown summary with the success
rates and their 95 % (Wilson) intervals, plus ``report.json`` with every number.
"""

from __future__ import annotations

import json
import shutil
from collections import defaultdict
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

from fsa_evolve.atomic import write_atomic
from fsa_evolve.draw import render, to_dot
from fsa_evolve.errors import InputError
from fsa_evolve.evaluation import evaluate_fsa, wilson_interval
from fsa_evolve.executors import Executor
from fsa_evolve.fsa_io import parse_fsa, read_fsa_document
from fsa_evolve.inputs import MAX_DEPTH, MAX_RUN_FILE, json_depth, read_text
from fsa_evolve.paths import slug
from fsa_evolve.figures import pyplot as _pyplot, save_figure as _save
from fsa_evolve.tasks import get_task


def _json(path: Path) -> Any:
    text = read_text(path, limit=MAX_RUN_FILE)
    if json_depth(text) > MAX_DEPTH:
        raise InputError(str(path), f"not valid JSON (nested deeper than {MAX_DEPTH} levels)")
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError(str(path), f"not valid JSON ({exc.msg})", f"line {exc.lineno}") from None


def read_run(run_dir: str | Path) -> dict[str, Any]:
    """What a run directory says about itself; a one-line error if it is not one."""
    run = Path(run_dir)
    if not (run / "run.json").is_file():
        raise InputError(str(run), "not a run directory (no run.json); make one with 'fsa-evolve evolve --out'")
    for name in ("summary.json", "stats.jsonl", "best.yaml"):
        if not (run / name).is_file():
            raise InputError(str(run), f"the run has no {name}: it has not finished (resume it with --resume)")
    meta = _json(run / "run.json")
    summary = _json(run / "summary.json")
    history = []
    for number, line in enumerate(read_text(run / "stats.jsonl", limit=MAX_RUN_FILE).splitlines(), start=1):
        if line.strip():
            if json_depth(line) > MAX_DEPTH:
                raise InputError(str(run / "stats.jsonl"), f"nested deeper than {MAX_DEPTH} levels", f"line {number}")
            try:
                history.append(json.loads(line))
            except json.JSONDecodeError as exc:
                raise InputError(str(run / "stats.jsonl"), f"not valid JSON ({exc.msg})", f"line {number}") from None
    validation = _json(run / "validation.json") if (run / "validation.json").is_file() else None
    budget = (meta.get("config") or {}).get("budget")
    if not isinstance(budget, int):
        raise InputError(str(run / "run.json"), "no step budget in the run's config", "config.budget")
    return {"dir": str(run), "task": meta.get("task"), "seed": meta.get("seed"), "summary": summary, "budget": budget,
            "history": history, "validation": validation}


def _band(histories: Sequence[Sequence[dict[str, Any]]], key: str = "best_so_far") -> tuple[np.ndarray, ...]:
    """Mean, min and max of ``key`` per generation; a run that stopped keeps its last value."""
    length = max(len(h) for h in histories)
    table = np.array([[h[min(g, len(h) - 1)][key] for g in range(length)] for h in histories])
    return np.arange(length), table.mean(axis=0), table.min(axis=0), table.max(axis=0)


def _held_out(history: Sequence[dict[str, Any]]) -> tuple[list[int], list[float]]:
    rows = [row for row in history if "holdout" in row]
    return [row["generation"] for row in rows], [100 * row["holdout"]["success_rate"] for row in rows]


def plot_seeds(histories: Sequence[Sequence[dict[str, Any]]], out: Path, *, title: str) -> Path:
    """Best fitness so far of every seed (its best noisy score), and, when the runs recorded
    it, what that FSA does on the run's fixed held-out scenarios."""
    plt = _pyplot()
    held = all(_held_out(h)[0] for h in histories)
    fig, axes = plt.subplots(2 if held else 1, 1, figsize=(7, 7 if held else 4), sharex=True, squeeze=False)
    ax = axes[0][0]
    gens, mean, low, high = _band(histories)
    ax.fill_between(gens, low, high, color="#90caf9", alpha=0.5, label=f"best to worst of {len(histories)} seeds")
    ax.plot(gens, mean, color="#1565c0", label="mean over seeds")
    for history in histories:
        ax.plot([row["generation"] for row in history], [row["best_so_far"] for row in history],
                color="#1565c0", alpha=0.15, linewidth=0.8)
    ax.set_ylabel("best fitness so far (lower is better;\nits best noisy score)")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend()
    if held:
        ax_held = axes[1][0]
        for k, history in enumerate(histories):
            g, rate = _held_out(history)
            ax_held.step(g, rate, where="post", color="#2e7d32", alpha=0.35, linewidth=0.9,
                         label="each seed's best so far on its held-out scenarios" if k == 0 else None)
        ax_held.set_ylim(-2, 102)
        ax_held.set_ylabel("success (%)")
        ax_held.grid(alpha=0.3)
        ax_held.legend(fontsize=8, loc="lower right")
    axes[-1][0].set_xlabel("generation")
    return _save(fig, out, dpi=110)


def plot_backends(group: Sequence[dict[str, Any]], out: Path, *, title: str) -> Path:
    """Per seed: symbolic and Drake success rates side by side, with their 95 % intervals."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7, 3.5))
    xs = np.arange(len(group))
    for offset, label, color, get in ((-0.2, "symbolic", "#1565c0", lambda r: r["symbolic"]),
                                      (0.2, "Drake", "#ef6c00", lambda r: r["validation"])):
        rates, low, high = [], [], []
        for r in group:
            data = get(r)
            k, n = (data["successes"], data["trials"]) if data else (0, 0)
            lo, hi = wilson_interval(k, n) if n else (0.0, 0.0)
            rates.append(k / n if n else 0.0)
            low.append(rates[-1] - lo)
            high.append(hi - rates[-1])
        ax.bar(xs + offset, rates, width=0.4, color=color, label=label, yerr=[low, high], capsize=2)
    ax.set_xticks(xs, [str(r["seed"]) for r in group])
    ax.set_xlabel("seed")
    ax.set_ylabel("success rate")
    ax.set_ylim(0, 1.05)
    ax.set_title(title)
    ax.legend(loc="lower right")
    ax.grid(alpha=0.3, axis="y")
    return _save(fig, out, dpi=110)


def _rate(successes: int, trials: int) -> str:
    low, high = wilson_interval(successes, trials)
    return f"{successes / trials:.1%} ({successes}/{trials}; {low:.1%} to {high:.1%})"


def make_report(run_dirs: Sequence[str], out: str | Path, *, trials: int, seed: int, executor: Executor,
                drake_trials: int = 0, validate: Callable[..., dict[str, Any]] | None = None,
                progress: Callable[[str], None] | None = None) -> dict[str, Any]:
    """``validate``: ``fsa_evolve.drake.validate.validate``, needed when ``drake_trials`` > 0 (the
    command line passes it: this module stays free of Drake)."""
    if drake_trials and validate is None:
        raise ValueError("drake_trials needs the Drake validate function")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    runs = [read_run(d) for d in run_dirs]
    by_task: dict[str, list[dict[str, Any]]] = defaultdict(list)
    for run in runs:
        task = get_task(str(run["task"]), source=f"{run['dir']}/run.json: task")
        document = read_fsa_document(Path(run["dir"]) / "best.yaml")
        fsa = parse_fsa(document, task.library.specs, source=f"{run['dir']}/best.yaml")
        budget = run["budget"]
        run["symbolic"] = evaluate_fsa(task, fsa, trials=trials, seed=seed, budget=budget, executor=executor)
        if drake_trials:
            run["validation"] = validate(task, fsa, trials=drake_trials, seed=seed, budget=budget,
                                         executor=executor)
        run["fsa"], run["specs"] = fsa, task.library.specs
        by_task[task.name].append(run)
        if progress is not None:
            progress(run["dir"])
    lines = ["# Results", "", f"Success rates on {trials} fresh symbolic scenarios (seed {seed})"
             + (f" and {drake_trials} Drake scenarios" if drake_trials else "") + "; 95 % Wilson intervals.", ""]
    report: dict[str, Any] = {"trials": trials, "seed": seed, "drake_trials": drake_trials, "tasks": {}}
    for name, group in sorted(by_task.items()):
        group.sort(key=lambda r: r["seed"])
        figure = plot_seeds([r["history"] for r in group], out / f"fitness_{slug(name)}.png",
                            title=f"task {name}: best fitness so far, {len(group)} seeds")
        best = max(group, key=lambda r: (r["symbolic"]["success_rate"], -len(r["fsa"])))
        drawing = out / f"best_{slug(name)}.png"
        try:
            render(to_dot(best["fsa"], best["specs"], title=f"{name}, seed {best['seed']}"), drawing)
        except Exception as exc:  # noqa: BLE001 - a missing Graphviz costs the drawing, not the report
            drawing = None
            lines.append(f"(the best FSA of '{name}' could not be drawn: {exc})")
        shutil.copyfile(Path(best["dir"]) / "best.yaml", out / f"best_{slug(name)}.yaml")
        converged = [r for r in group if r["summary"].get("stop_reason") == "target"]
        pooled = sum(r["symbolic"]["successes"] for r in group), sum(r["symbolic"]["trials"] for r in group)
        lines += [f"## Task {name}", "", f"![fitness]({figure.name})", ""]
        if any(r["validation"] for r in group):
            compared = plot_backends(group, out / f"backends_{slug(name)}.png",
                                     title=f"task {name}: symbolic and Drake success per seed")
            lines += [f"![symbolic and Drake]({compared.name})", ""]
        if drawing is not None:
            lines += [f"Best FSA (seed {best['seed']}, file `best_{slug(name)}.yaml`):", "",
                      f"![best]({drawing.name})", ""]
        header = "| seed | generations | stopped | states | symbolic success | Drake success |"
        lines += [header, "|---:|---:|:--|---:|:--|:--|"]
        rows = []
        for r in group:
            s, v = r["symbolic"], r["validation"]
            drake = _rate(v["successes"], v["trials"]) if v else "not validated"
            lines.append(f"| {r['seed']} | {r['summary']['generations']} | {r['summary'].get('stop_reason')} | "
                         f"{r['summary'].get('states')} | {_rate(s['successes'], s['trials'])} | {drake} |")
            rows.append({"dir": r["dir"], "seed": r["seed"], "generations": r["summary"]["generations"],
                         "stop_reason": r["summary"].get("stop_reason"), "seconds": r["summary"].get("seconds"),
                         "states": r["summary"].get("states"),
                         "symbolic": s, "drake": None if not v else {k: v[k] for k in (
                             "successes", "trials", "success_rate", "symbolic_success_rate") if k in v}})
        gens = [r["summary"]["generations"] for r in converged]
        lines += ["", f"Converged (stopped on the target) in {len(converged)} of {len(group)} runs"
                  + (f", after {int(np.median(gens))} generations (median; {min(gens)} to {max(gens)})"
                     if gens else "") + f". All seeds pooled: {_rate(*pooled)} in the symbolic world.", ""]
        report["tasks"][name] = {"runs": rows, "converged": len(converged), "figure": figure.name,
                                 "best": {"seed": best["seed"], "file": f"best_{slug(name)}.yaml"}}
    write_atomic(out / "summary.md", "\n".join(lines) + "\n")
    write_atomic(out / "report.json", json.dumps(report, indent=1) + "\n")
    return report
