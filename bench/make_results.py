"""docs/results.md and docs/performance.md, made from the result files in bench/results/.

    python bench/make_results.py            # write both documents
    python bench/make_results.py --check    # exit 1 if either differs from what the files give

Every table and figure of the two documents is computed here from a committed result file
(JSON with the command that made it, the commit, the date and the machine); the documents
name the file under each table. To change a number, run the command again and then this
script; never edit the documents by hand.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import subprocess
from pathlib import Path
from typing import Any

from fsa_evolve.atomic import write_atomic
from fsa_evolve.evaluation import wilson_interval

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "bench" / "results"
DOCS = ROOT / "docs"
PROVENANCE = ("command", "commit", "date", "machine")

# What the papers report, for comparison (the papers' own figures, not measured here).
PAPER = {"reach": "the paper: 1,633 generations; 323 of 395 starts (82 %)",
         "stack": "the paper: 603 generations; 20 of 20 scenarios"}
TASKS = {  # task -> what it asks, in one line
    "grasp": "the symbolic grasp world: detect, move the gripper, check the alignment, grasp, check the grasp",
    "reach": "drive to an object with a net-made motion and push it 5 cm (no hand-made motion offered)",
    "stack_approach": "stack two objects of different shapes, with every skill of the world (approach included) "
                      "and the evolved reach FSA",
    "stack_approach_flat": "the same without the reach FSA",
    "stack": "stack two objects with the evolved move_to_grasp FSA as a skill, and no hand-made motion",
    "stack_flat": "the same without the move_to_grasp FSA: the motion must come from an evolved net",
}
SEEDS_TASKS = ("grasp", "reach")  # the tasks measured on seeds 1 to 10; the others on untuned seeds only
# The reuse comparison on untuned seeds: (task with the evolved FSA, its result file's suffix,
# the task without it, its suffix); the variants both files hold are compared.
REUSE_UNTUNED = (("stack", "-cap100", "stack_flat", "-cap100"),)


class MissingResult(Exception):
    pass


def load(name: str) -> dict[str, Any]:
    path = RESULTS / name
    if not path.is_file():
        raise MissingResult(f"{path.relative_to(ROOT)}: missing; run the command that makes it (see bench/)")
    data = json.loads(path.read_text())
    missing = [k for k in PROVENANCE if k not in data]
    if missing:
        raise MissingResult(f"{path.relative_to(ROOT)}: no {missing[0]!r}: every result file records "
                            + ", ".join(PROVENANCE))
    return data


def pct(x: float, digits: int = 1) -> str:
    return f"{100 * x:.{digits}f} %"


def rate(successes: int, trials: int) -> str:
    low, high = wilson_interval(successes, trials)
    return f"{pct(successes / trials)} ({successes}/{trials}; {pct(low)} to {pct(high)})"


def source(name: str, data: dict[str, Any]) -> str:
    m = data["machine"]
    return (f"*`bench/results/{name}`: `{data['command']}` at {data['commit']}, {data['date']}, "
            f"{m['cpu']}, {m['cores']} cores, {m['memory_gib']} GiB, Python {m['python']}.*")


def table(header: list[str], rows: list[list[str]], align: str) -> list[str]:
    return ["| " + " | ".join(header) + " |", "|" + "|".join(align) + "|",
            *("| " + " | ".join(r) + " |" for r in rows)]


# --- results.md ---------------------------------------------------------------------------------


def seeds_section(task: str) -> list[str]:
    name = f"seeds-{task}.json"
    data = load(name)
    what = TASKS[task]
    rows, lines = data["rows"], [f"### `{task}`", "", what[0].upper() + what[1:] + ".", ""]
    n = data["test_trials"]
    body = []
    for r in rows:
        drake = rate(r["drake_successes"], r["drake_trials"]) if r["drake_trials"] else ""
        body.append([str(r["seed"]), str(r["generations"]), r["stop_reason"], str(r["states"]),
                     f"{r['seconds']:.0f}", rate(r["symbolic_successes"], r["symbolic_trials"])]
                    + ([drake] if any(x["drake_trials"] for x in rows) else []))
    header = ["seed", "generations", "stopped", "states", "wall s", f"success on {n} fresh scenarios"]
    if any(r["drake_trials"] for r in rows):
        header.append("Drake")
    lines += table(header, body, ["---:"] * 5 + [":--"] * (len(header) - 5))
    converged = [r["generations"] for r in rows if r["stop_reason"] == "target"]
    pooled = sum(r["symbolic_successes"] for r in rows), sum(r["symbolic_trials"] for r in rows)
    reached = sum(r["symbolic_successes"] / r["symbolic_trials"] >= 0.98 for r in rows)
    summary = (f"{len(converged)} of {len(rows)} seeds converge (stop on the target)"
               + (f", after a median of {statistics.median(converged):g} generations ({min(converged)} to "
                  f"{max(converged)})" if converged else "")
               + f"; pooled success {rate(*pooled)}; {reached} of {len(rows)} at 98 % or more.")
    lines += ["", summary]
    if task in PAPER:
        lines += ["", f"For comparison, {PAPER[task]}."]
    return lines + ["", source(name, data), ""]


RELIABILITY = {"defaults": "the task's defaults (a stop test sure of the target, no stop on stall)",
               "earlier_defaults": "the task's defaults when measured (no stop test of a success rate; a stop on "
                                   "stall)",
               "staged": "the staged stop rule and the finalists' race",
               "restarts": "the staged rule and restarts after 30 stalled generations",
               "islands": "the staged rule and 4 islands, migration every 10 generations",
               "uncapped": "the staged rule and no stop on stall",
               "strict": "the staged rule without its margin (it must be sure of the target itself)",
               "resample": "`strict`, and elites that keep their trials (the leader on them is the best so far)",
               "resample_restarts": "`resample`, and restarts when one genome has led 30 generations",
               "trials20": "`strict`, with 20 scenarios per evaluation",
               "trials20_restarts": "`trials20`, and restarts after 30 stalled generations",
               "trials20_uncapped": "`trials20`, and no stop on stall",
               "strict_restarts": "`strict`, and restarts after 30 stalled generations",
               "strict_uncapped": "`strict`, and no stop on stall",
               "strict_long": "`strict_uncapped`, with a cap of 600 generations",
               "resample_long": "`resample`, no stop on stall and a cap of 600 generations",
               "budget40": "the task's defaults with 40 steps per episode",
               "budget80": "the task's defaults with 80 steps per episode",
               "budget120": "the task's defaults with 120 steps per episode",
               "cap100": "the task's defaults with a cap of 100 generations"}
RELIABILITY_TASKS = ("reach", "move_to_grasp", "stack_approach", "stack", "stack_flat")
RELIABILITY_ROUNDS = (("", "", "The staged variants here could test an FSA twice and raced no FSA from their stop "
                       "tests; the runs of the next table have neither."),
                      ("-strict", ": the stop test without a margin, and more evidence", ""),
                      ("-resample", ": elites that keep their trials, 600 generations", ""),
                      ("-defaults", ": the task's defaults, in the calibrated world", ""),
                      ("-budgets", ": the step budget, in the calibrated world", "The budget of the task's "
                       "defaults was chosen on these seeds."),
                      ("-cap100", ": 100 generations, in the calibrated world", "Seeds 11 to 20: a run of "
                       "`stack_flat` at 80 steps takes about 3 s a generation here, 15 minutes to the 300-generation "
                       "cap."),
                      ("-heldout", ": the task's defaults on seeds not used to choose them", "Seeds 31 to 50: "
                       "the budget was chosen on 11 to 30."))


def named(variant: str) -> str:
    """A variant's name in the tables: ``today``, in the files measured before the defaults
    changed, is the defaults of then."""
    return "earlier_defaults" if variant == "today" else variant


def trials(task: str, variant: dict[str, Any], data: dict[str, Any]) -> int:
    """Scenarios per evaluation in a variant of ``task``: the settings its runs recorded; in a
    file older than that record, the variant's own, else the task's defaults at the file's commit."""
    import yaml

    if "config" in variant:
        return variant["config"]["trials"]
    if "trials" in variant["settings"]:
        return variant["settings"]["trials"]
    then = subprocess.run(["git", "show", f"{data['commit'].split('+')[0]}:config/{task}.yaml"], cwd=ROOT,
                          capture_output=True, text=True, check=True).stdout
    return yaml.safe_load(then)["trials"]


def reliability_section() -> list[str]:
    """One task per result file reliability-T.json, every variant on the same seeds."""
    present = [(f"{t}{suffix}", t, heading, note) for t in RELIABILITY_TASKS
               for suffix, heading, note in RELIABILITY_ROUNDS if (RESULTS / f"reliability-{t}{suffix}.json").is_file()]
    if not present:
        return []
    lines = ["## Evolution on seeds no one tuned to", "",
             "A user runs one seed. Each task evolved with seeds 11 to 30 (1 to 10 chose the settings), under "
             "its own settings and under variants meant to make every run work, each best FSA then re-tested "
             "on fresh scenarios (`fsa-evolve report`, the same scenarios for every variant). The staged "
             "stop rule and the mechanisms are described in [design.md](design.md#genome-operators-and-engine); "
             "`python bench/reliability.py T` makes each table. Runs went two at a time, some of them beside "
             "other benchmarks, so their wall times are rough: the episodes of evolution (evaluations times "
             "scenarios each, stop tests not counted) compare the cost.", ""]
    for stem, task, heading, note in present:
        name = f"reliability-{stem}.json"
        data = load(name)
        target, variants = data["target"], data["variants"]
        note = note if any(k != "today" for k in variants) else ""
        lines += [f"### `{task}`{heading}", "", f"The target: {pct(target, 0)} success on {data['trials']:,} fresh "
                  f"scenarios.{' ' + note if note else ''}", ""]
        body = []
        for key, v in variants.items():
            rows = v["rows"]
            rates = sorted(r["success_rate"] for r in rows)
            stopped = [r["success_rate"] for r in rows if r["stop_reason"] == "target"]
            body.append([f"{named(key)}: {RELIABILITY.get(named(key), key)}", f"{v['reached']} of {len(rows)}",
                         pct(statistics.median(rates)), pct(rates[0]),
                         f"{statistics.median(r['generations'] for r in rows):g}",
                         f"{statistics.mean(episodes(task, v, data)):,.0f}",
                         f"{sum(r['seconds'] for r in rows) / len(rows):.0f}", f"{len(stopped)} of {len(rows)}",
                         pct(min(stopped)) if stopped else ""])
        lines += table(["variant", f"seeds at {pct(target, 0)} or more", "median success", "worst seed",
                        "generations (median)", "episodes (mean, thousands)", "wall s per run (mean)", "stopped on target",
                        "worst of those"], body, [":--"] + ["---:"] * 8)
        resumed = [r for v in variants.values() for r in v["rows"] if r.get("resumed", False)]
        if resumed:  # a run resumed without its clock (seconds_before null) timed its last process only
            part = sum(r.get("seconds_before") is None for r in resumed)
            lines += ["", f"{len(resumed)} of these runs were interrupted and resumed (their results are those of "
                      "an uninterrupted run); "
                      + ("their wall time counts the resumed part only." if part == len(resumed) else
                         f"the wall time of {part} of them counts the resumed part only." if part else
                         "their wall time counts every part.")]
        staged = [r for key, v in variants.items() if key != "today" for r in v["rows"]]
        misses = [r for r in staged if r["success_rate"] < target and r["stop_reason"] != "target"]
        held = [r["success_rate"] for r in staged if r["stop_reason"] == "target"]
        if staged and held:
            at = sum(h >= target for h in held)
            near = sum(h >= target - 0.02 for h in held) - at
            today = [r["success_rate"] for r in variants.get("today", {"rows": []})["rows"]
                     if r["stop_reason"] == "target"]
            lines += ["", f"Under the staged rule's variants {len(held)} runs stopped on the target: {at} of them "
                      f"reached it on the fresh scenarios, {near} more {'was' if near == 1 else 'were'} within 2 points "
                      f"of it and "
                      f"{len(held) - at - near} below (the worst {pct(min(held))})"
                      + (f"; `earlier_defaults` (no stop test) stopped {len(today)} runs, {sum(h < target for h in today)} of them "
                         f"short of the target (the worst {pct(min(today))})" if today else "")
                      + (". The staged variants' other misses are runs that never passed: "
                         + ", ".join(f"{sum(r['stop_reason'] == why for r in misses)} {what}"
                                     for why, what in (("stall", "stopped on stall"), ("generations", "ran to the cap"))
                                     if any(r["stop_reason"] == why for r in misses)) if misses else
                         ". The staged variants missed the target on no other run")
                      + "."]
        lines += ["", "Seed by seed (success on the fresh scenarios, with its Wilson interval; * the run stopped "
                  "on the target):", ""]
        keys = list(variants)
        body = []
        for k, seed in enumerate(data["seeds"]):
            cells = []
            for key in keys:
                r = variants[key]["rows"][k]
                low, high = r["success_rate_ci95"]
                cells.append(f"{pct(r['success_rate'])}{'*' if r['stop_reason'] == 'target' else ''} "
                             f"({pct(low, 0)} to {pct(high, 0)})")
            body.append([str(seed), *cells])
        lines += table(["seed", *map(named, keys)], body, ["---:"] + [":--"] * len(keys))
        lines += ["", source(name, data), ""]
    return lines


def budgets_section() -> list[str]:
    """The best FSAs of reliability results re-tested with more steps (bench/budgets.py)."""
    present = sorted(RESULTS.glob("budgets-*.json"))
    if not present:
        return []
    files = [load(path.name) for path in present]
    own = sorted({d["own_budget"] for d in files})
    lines = ["### More steps per episode", "",
             f"The best FSAs above, re-tested on the same fresh scenarios with more steps per episode than the "
             f"{' or '.join(map(str, own))} they evolved with (`python bench/budgets.py NAME`):", ""]
    body = []
    for d in files:
        for variant, v in d["variants"].items():
            for budget in d["budgets"]:
                k = [r["successes"][str(budget)] for r in v["rows"]]
                rates = [x / d["trials"] for x in k]
                body.append([f"`{d['task']}`", variant, f"{budget}{' (its own)' if budget == d['own_budget'] else ''}",
                             f"{sum(x >= d['target'] for x in rates)} of {len(rates)}", pct(statistics.median(rates)),
                             pct(min(rates)), rate(sum(k), d["trials"] * len(k))])
    lines += table(["task", "variant", "steps", f"seeds at {pct(files[0]['target'], 0)} or more", "median success",
                    "worst seed", "pooled success"], body, [":--", ":--", "---:", "---:", "---:", "---:", ":--"])
    for path, d in zip(present, files):
        lines += ["", source(path.name, d)]
    return lines + [""]


def offered(task: str) -> str:
    """The evolved FSA ``task`` offers as a skill, as a table cell; "no" for none."""
    from fsa_evolve.runtime import PREFIX
    from fsa_evolve.tasks import get_task

    files = [name[len(PREFIX):] for name in get_task(task).library.names if name.startswith(PREFIX)]
    return ", ".join(f"`{f}`" for f in files) or "no"


def reuse_section() -> list[str]:
    return ["## Reuse", ""] + reuse_untuned()


def episodes(task: str, variant: dict[str, Any], data: dict[str, Any]) -> list[float]:
    """Each run's episodes of evolution (evaluations times scenarios each), in thousands."""
    return [r["evaluations"] * trials(task, variant, data) / 1000 for r in variant["rows"]]


def reuse_untuned() -> list[str]:
    """The reuse comparison on untuned seeds: the variants both tasks' result files hold."""
    from scipy.stats import fisher_exact, mannwhitneyu

    lines = []
    for with_fsa, with_suffix, without, without_suffix in REUSE_UNTUNED:
        names = {with_fsa: f"reliability-{with_fsa}{with_suffix}.json",
                 without: f"reliability-{without}{without_suffix}.json"}
        files = {t: load(name) for t, name in names.items()}
        if len({(d["target"], d["trials"], tuple(d["seeds"])) for d in files.values()}) != 1:
            raise MissingResult(f"{' and '.join(names.values())}: not the same seeds, target and re-tests")
        data = files[with_fsa]
        common = [v for v in data["variants"] if v in files[without]["variants"]]
        if not common:
            raise MissingResult(f"{' and '.join(names.values())}: no variant in common to compare")
        for variant in common:
            runs = {t: files[t]["variants"][variant] for t in files}
            lines += [f"On seeds {data['seeds'][0]} to {data['seeds'][-1]} (untuned), both under `{variant}` "
                      f"({RELIABILITY.get(variant, variant)}), each best FSA re-tested on {data['trials']:,} fresh "
                      "scenarios:", ""]
            body = []
            for task, v in runs.items():
                rows = v["rows"]
                rates = sorted(r["success_rate"] for r in rows)
                pooled = sum(r["successes"] for r in rows), sum(r["trials"] for r in rows)
                body.append([f"`{task}`", offered(task), f"{v['reached']} of {len(rows)}", rate(*pooled),
                             pct(statistics.median(rates)), pct(rates[0]),
                             f"{statistics.median(r['generations'] for r in rows):g}",
                             f"{statistics.mean(episodes(task, v, files[task])):,.1f}",
                             f"{statistics.mean(r['seconds'] for r in rows):.0f}"])
            lines += table(["task", "evolved FSA offered", f"seeds at {pct(data['target'], 0)} or more",
                            "pooled success", "median", "worst seed", "generations (median)",
                            "episodes (mean, thousands)", "wall s per run (mean)"], body,
                           [":--", ":--", "---:", ":--", "---:", "---:", "---:", "---:", "---:"])
            a, b = ([r["success_rate"] for r in v["rows"]] for v in runs.values())
            test = mannwhitneyu(a, b, alternative="two-sided")
            cost = mannwhitneyu(*(episodes(t, v, files[t]) for t, v in runs.items()), alternative="two-sided")
            reached = [[v["reached"], len(v["rows"]) - v["reached"]] for v in runs.values()]
            seeds = fisher_exact(reached, alternative="two-sided")
            lines += ["", f"With the evolved FSA against without it: seeds at the target, Fisher's exact test, "
                      f"two-sided p = {seeds.pvalue:.2g}; success seed by seed, Mann-Whitney U (of the runs with "
                      f"it) = {test.statistic:g}, two-sided p = {test.pvalue:.2g}; episodes of evolution, U = "
                      f"{cost.statistic:g}, p = {cost.pvalue:.2g} ({len(a)} and {len(b)} runs). "
                      f"(From `{names[with_fsa]}` and `{names[without]}`.)", ""]
        if with_fsa in PAPER:
            lines += [f"For comparison, {PAPER[with_fsa]}.", ""]
    return lines


def odds_section() -> list[str]:
    name = "drake_odds.json"
    data = load(name)
    lines = ["## FSAs of the uncalibrated world in the episodic Drake world", "",
             "Measured on the FSAs shipped before the calibrated world. "
             "`fsa-evolve validate` runs every trial twice on the same scenario: in the symbolic world and "
             "with Drake-backed skills. With `--odds symbolic` (the default) Drake's push, grasp and place "
             "first draw the symbolic world's odds (0.9, 0.6, 0.8), as evolution saw them, so a Drake "
             "success is physics *and* that coin: the number says how the FSA does in a world as "
             "unreliable as the one it was evolved in, with real kinematics and contact. With "
             "`--odds none` physics alone decides: the number says what the physics allows, with "
             "skills that never fail by chance.", ""]
    by = {}
    for r in data["rows"]:
        by.setdefault(r["fsa"], {})[r["odds"]] = r
    body = []
    for fsa, modes in by.items():
        s, n = modes["symbolic"], modes["none"]
        body.append([f"`{fsa}`", str(s["trials"]), rate(s["symbolic_successes"], s["trials"]),
                     rate(s["drake_successes"], s["trials"]), rate(n["drake_successes"], n["trials"]),
                     f"{s['wall_seconds'] + n['wall_seconds']:.0f}"])
    lines += table(["FSA", "scenarios", "symbolic", "Drake, `--odds symbolic`", "Drake, `--odds none`", "wall s"],
                   body, [":--", "---:", ":--", ":--", ":--", "---:"])
    return lines + ["", source(name, data), ""]


CALIBRATIONS = ("reach", "stack")  # config/calibration/<name>.yaml
CELLS = {"success_met": "succeeds, checks met", "success_off_aim": "succeeds, every check but the aim met",
         "success_short": "succeeds, the path not in the map but the object nearer than its reach",
         "success_unmet": "succeeds, other checks not met (beyond or beside the map's reach)",
         "success_retry": "succeeds on a retry, nothing moved since the failure",
         "topple": "knocks its object over, given a failure", "let_go": "opens the hand, given a failure",
         "topple_top": "the object put down falls over, given a let-go",
         "topple_bottom": "the object below falls over, given a let-go"}


def calibration_section() -> list[str]:
    """The shipped calibration files (config/calibration/): their odds and their held-out check."""
    from fsa_evolve.calibration import load_calibration

    lines = ["## The calibrated symbolic world", "",
             "`fsa-evolve calibrate` stands the robot at random spots before the task's first object and runs "
             "push (a random distance), or grasp and then place, through the robot's own skills in the continuous "
             "Drake world; each attempt is counted by whether the symbolic world's checks held on that state "
             "(aim within 2 cm, the path in the reachability map, an upright object, a support that holds it); "
             "a first attempt that fails and leaves its object standing is tried again after a look. "
             "Odds are successes of attempts with their 95 % Wilson intervals; a push's by distance.", ""]
    held_rows = []
    for name in CALIBRATIONS:
        path = ROOT / "config" / "calibration" / f"{name}.yaml"
        cal = load_calibration(path)
        prov = cal.provenance
        body = []
        for skill in ("push", "grasp", "place"):
            if not cal.calibrated(skill):
                continue
            rows = getattr(cal, skill)
            for cell, value in rows.items():
                if skill == "push" and not any(r.trials for r in value):
                    body.append([skill, CELLS[cell], "no attempts"])
                elif skill == "push":
                    edges = cal.distance_bins
                    for k, r in enumerate(value):
                        body.append([skill, f"{CELLS[cell]}, {100 * edges[k]:.1f} to {100 * edges[k + 1]:.1f} cm",
                                     rate(r.successes, r.trials) if r.trials else "no attempts"])
                else:
                    body.append([skill, CELLS[cell], rate(value.successes, value.trials) if value.trials
                                 else "no attempts"])
        lines += [f"`config/calibration/{name}.yaml` (task `{cal.task}`; {', '.join(f'{n} {s} samples' for s, n in prov['samples'].items())}, "
                  f"{prov['wall_seconds']:.0f} s on {prov['workers']} workers):", ""]
        lines += table(["skill", "odd", "measured"], body, [":--", ":--", ":--"])
        lines += ["", f"*`{prov['command']}`, {prov['date']}, {prov['machine']}.*", ""]
        held = prov["held_out"]
        for skill in ("push", "grasp", "place"):
            if skill in held:
                row = held[skill]
                ph = row["physics"]
                held_rows.append([f"`{name}`", skill, rate(ph["successes"], ph["trials"]), pct(row["symbolic"]),
                                  f"{pct(row['calibration_ci95'][0])} to {pct(row['calibration_ci95'][1])}"])
    lines += ["Held out: states from sample numbers no calibration draws, each attempt in physics and, from the same "
              "state and estimate, 100 times in the calibrated symbolic world:", ""]
    lines += table(["calibration", "skill", "physics", "calibrated symbolic world", "the calibration's interval"],
                   held_rows, [":--", ":--", ":--", "---:", ":--"])
    return lines + [""]


ROS_TASKS = ("reach", "stack_approach")
WORLDS_TASKS = ("reach", "move_to_grasp", "stack_approach")  # the three-worlds files, worlds-T.json


def why(d: dict[str, Any], trial: dict[str, Any]) -> str:
    """What the robot's own account (the skill server's events) and the referee say about a
    trial on which ROS and in-process Drake disagree: the first of these that fits."""
    events = d["ros_events"]
    text = " | ".join(events)
    referee = trial["referee"] or {}
    if d["ros_reason"]:
        return "the run aborted: " + d["ros_reason"][:60]
    if d["ros"]:
        return "in-process Drake found no IK path where the robot did" if "no collision-free IK path" in " ".join(
            d["drake_physics"]) else "in-process Drake failed where the robot did not"
    if any(f"tilted {a} degrees" in text for a in range(31, 181)):
        return "the object tipped over in a push"
    if trial["outcome"] == "succeeded":
        return "perception judged the last skill a success (within noise of its threshold), the referee did not"
    if referee.get("fallen"):
        return "an object fell off the table"
    failed_place = next((i for i, e in enumerate(events) if e.startswith("place:") and "is not on" in e), None)
    if failed_place is not None and any(e.startswith("grasp:") and e.endswith("0.0 cm lifted")
                                        for e in events[failed_place:]):
        return "after a failed place, every grasp lifted nothing"
    if "moved" in text:
        return "the pushes stopped short of 5 cm once the tool backed away"
    return "the FSA ran out of steps"


def ros_section() -> list[str]:
    lines = ["## FSAs of the uncalibrated world through ROS", "",
             "Measured on the FSAs shipped before the calibrated world, against the per-skill (episodic) "
             "in-process world, then the default. "
             "`fsa-evolve validate --backend ros --compare drake`: the executive runs the FSA through ROS, its "
             "skills driving the simulated PR2 (`drake_robot.py`) through the robot's interfaces only and "
             "deciding outcomes from what the robot reports; the simulated robot's referee and the task's "
             "score say whether a trial succeeded. In-process Drake runs the same scenarios with `--odds none` "
             "(physics alone, as on the robot). The physics differs in one way that matters: through ROS it "
             "runs on, so an object that falls over stays lying, while in-process every skill's scene stands "
             "each object up again where it was. After a place that fails and knocks the small object onto "
             "its side, the robot's grasps, aimed at its standing height, close on nothing (checked in-process "
             "with the same skills on trials 3 and 27: the small box lay at 90 degrees).", ""]
    body, kinds = [], {}
    for task in ROS_TASKS:
        name = f"ros-{task}.json"
        data = load(name)
        n = data["trials"]
        body.append([measured_fsa(data), str(n), rate(data["successes"], n), rate(data["drake_successes"], n),
                     str(len(data["disagreements"])), f"{data['time_split']['wall_per_trial']:.1f}"])
        trials = {t["trial"]: t for t in data["per_trial"]}
        for d in data["disagreements"]:
            kinds.setdefault((task, why(d, trials[d["trial"]])), []).append(d["trial"])
    lines += table(["FSA", "scenarios", "through ROS", "in-process Drake", "disagreements", "wall s per trial"],
                   body, [":--", "---:", ":--", ":--", "---:", "---:"])
    lines += ["", "The disagreements, by what the robot's account (the skill server's events) says:", ""]
    rows = [[f"`{task}`", reason, str(len(trials)), ", ".join(map(str, trials))]
            for (task, reason), trials in sorted(kinds.items(), key=lambda kv: (kv[0][0], -len(kv[1])))]
    lines += table(["task", "why", "trials", "which"], rows, [":--", ":--", "---:", ":--"])
    lines.append("")
    for task in ROS_TASKS:
        lines += [source(f"ros-{task}.json", load(f"ros-{task}.json")), ""]
    return lines


def worlds_why(t: dict[str, Any]) -> str:
    """What the robot's account says of a trial on which the worlds disagree: the first cue that fits."""
    text = " | ".join(t["ros_events"])
    referee = t["ros_referee"] or {}
    if any(f"tilted {a} degrees" in text for a in range(31, 181)) or referee.get("toppled"):
        return "an object tipped over"
    if referee.get("fallen"):
        return "an object fell off the table"
    if "0.0 cm lifted" in text:
        return "a grasp lifted nothing"
    if "is not on" in text:
        return "a place missed"
    if "moved" in text and not t["ros"]:
        return "a push moved its object less than 5 cm"
    if t["ros_outcome"] == "timeout":
        return "the FSA ran out of steps"
    if t["ros_outcome"] == "succeeded" and not t["ros"]:
        return "the FSA said succeeded; the task's test of the final poses did not pass"
    return "the robot's account names no failure" if t["ros"] else "the last skill failed"


ROBOT_FIXES = "1c85116"  # the robot's skills: a rise before a joint or base motion, fingers square on a box
REFEREE_FIX = "6e45709"  # in-process, the simulation rests before a base motion; an activity's start moves with the base


def _measured_after(path: str, commit: str) -> bool:
    """Whether the last commit that changed ``path`` descends from ``commit`` (in this clone)."""

    last = subprocess.run(["git", "log", "-1", "--format=%H", "--", path], cwd=ROOT, capture_output=True,
                          text=True).stdout.strip()
    return bool(last) and subprocess.run(["git", "merge-base", "--is-ancestor", commit, last], cwd=ROOT,
                                         capture_output=True).returncode == 0


def calibration_age() -> str:
    """Which calibration files predate the robot skills' fixes (for those, the symbolic column,
    and the world the shipped FSAs were evolved in, is the world they measured)."""
    import yaml

    names = ("reach.yaml", "stack.yaml")
    old = [name for name in names if not _measured_after(f"config/calibration/{name}", ROBOT_FIXES)]
    if not old:
        return "The calibration files were measured on the Drake world of these runs."
    dates = {name: str(yaml.safe_load((ROOT / "config" / "calibration" / name).read_text())["provenance"]["date"])
             for name in old}
    new = [f"`config/calibration/{n}`" for n in names if n not in old]
    return (("The calibration file " + " and ".join(new) + " was measured on the Drake world of these runs; "
             if new else "The calibration files ")
            + ", ".join(f"`config/calibration/{n}` of {d}" for n, d in dates.items())
            + (" was" if len(old) == 1 else " were")
            + " measured before the robot's skills raised a low tool before a joint or base motion and "
              "closed the fingers square on a box's faces (commit " + ROBOT_FIXES + "): for its task the "
              "symbolic column is the world it measured, the one the shipped FSA was evolved in.")


def replaced_at(data: dict[str, Any]) -> str | None:
    """The commit a three-worlds or ROS file measured at, when its FSA in config/fsa/ has
    changed since the measurement; None when the file there is the one measured."""
    commit = data["commit"].split("+")[0]
    then = subprocess.run(["git", "show", f"{commit}:{data['fsa']}"], cwd=ROOT, capture_output=True, text=True)
    return None if then.returncode == 0 and then.stdout == (ROOT / data["fsa"]).read_text() else commit[:7]


def measured_fsa(data: dict[str, Any]) -> str:
    """How a measured FSA is named in a table: its path, and when replaced since, the commit."""
    commit = replaced_at(data)
    return f"`{data['fsa']}`" + (f" as shipped at {commit} (replaced since)" if commit else "")


def shipped_section() -> list[str]:
    """How each FSA in config/fsa/ was made and chosen, from its own provenance."""
    import yaml

    lines = ["## The shipped FSAs", "",
             "Each FSA in `config/fsa/` is the best FSA of one `fsa-evolve evolve --task T --seed S` run with the "
             "task's defaults; its provenance (at the end of the file) records the run, and a test evolves the "
             "`reach` and `move_to_grasp` ones again and compares them state for state, and replays the run's end-of-run re-test of "
             "the others.", ""]
    body = []
    for path in sorted((ROOT / "config" / "fsa").glob("*.yaml")):
        p = yaml.safe_load(path.read_text())["provenance"]
        body.append([f"`config/fsa/{path.name}`", f"`{p['task']}`", str(p["seed"]), str(p["generation"] + 1),
                     p["stop_reason"], rate(round(p["confirmed_success_rate"] * p["confirmed_trials"]),
                                           p["confirmed_trials"]), p.get("chosen", "")])
    lines += table(["file", "task", "seed", "generations", "stopped", "confirmed on fresh scenarios", "how it was chosen"],
                   body, [":--", ":--", "---:", "---:", ":--", ":--", ":--"])
    return lines + [""]


def worlds_section() -> list[str]:
    lines = ["## The shipped FSAs in three worlds", "",
             "`python bench/three_worlds.py --fsa FSA`: the same scenarios (drawn with a seed no run tuned on) "
             "in the calibrated symbolic world, in the continuous Drake world in-process (one simulation per "
             "trial, the robot's own skills driving it) and through ROS on the simulated PR2 "
             "(`drake_robot.py`, the executive and the skill servers). Pairs are compared trial by trial with "
             "the exact two-sided McNemar test (the trials one world wins and the other loses).", "",
             calibration_age(), ""]
    body, split = [], []
    for task in WORLDS_TASKS:
        name = f"worlds-{task}.json"
        data = load(name)
        w = data["worlds"]
        cells = [rate(w[k]["successes"], w[k]["trials"]) for k in ("symbolic", "drake", "ros")]
        pairs = [f"{row['points']:+.1f} points, " + (f"p = {row['p']:.2f}" if row["p"] >= 0.001 else "p < 0.001")
                 for row in data["pairs"].values()]
        body.append([measured_fsa(data), str(data["trials"]), *cells, *pairs])
        split += [[f"`{task}`", str(t["trial"]), *("yes" if t[k] else "no" for k in ("symbolic", "drake", "ros")),
                   worlds_why(t)] for t in data["disagreeing_trials"]]
    pair_names = [p.replace("-", " − ").replace("drake", "Drake").replace("ros", "ROS")
                  for p in load(f"worlds-{WORLDS_TASKS[0]}.json")["pairs"]]
    lines += table(["FSA", "scenarios", "symbolic", "Drake in-process", "through ROS", *pair_names], body,
                   [":--", "---:", ":--", ":--", ":--", ":--", ":--", ":--"])
    lines += ["", "The trials on which any two worlds disagree, with what the robot's account (the skill server's "
                  "last events and the referee) says:", ""]
    lines += table(["task", "trial", "symbolic", "Drake", "ROS", "the robot's account"], split,
                   [":--", "---:", ":--", ":--", ":--", ":--"])
    only_ros = {task: sum(t["ros"] and not t["drake"] for t in load(f"worlds-{task}.json")["disagreeing_trials"])
                for task in WORLDS_TASKS}
    before = [task for task in WORLDS_TASKS if not _measured_after(f"bench/results/worlds-{task}.json", REFEREE_FIX)]
    after = {task: n for task, n in only_ros.items() if task not in before}
    text = "Where ROS succeeded and in-process Drake did not (" + ", ".join(
        f"`{task}`: {n}" for task, n in only_ros.items()) + "), the robot's account names no failure."
    if before:
        text += (" " + " and ".join(f"`{t}`" for t in before) + (" was" if len(before) == 1 else " were")
                 + " measured before the in-process referee's fix (commit " + REFEREE_FIX + "): the in-process "
                 "simulation seldom came to rest between skills, so a push, a base motion and another push could "
                 "be one activity, whose start the referee compared with its end across two base frames (`reach` "
                 "trial 103 was such a run; it succeeds in-process since). Now the in-process robot rests before "
                 "it drives, as the wall time a ROS skill plans lets it, and the start moves with the base.")
    if any(after.values()):
        text += (" For " + " and ".join(f"`{t}`" for t, n in after.items() if n) + ", measured after it, the two "
                 "run the same simulated robot and skills, so these trials are a difference between them beyond "
                 "the transport that is not explained yet.")
    lines += ["", text]
    lines.append("")
    for task in WORLDS_TASKS:
        lines += [source(f"worlds-{task}.json", load(f"worlds-{task}.json")), ""]
    return lines


SWARM_LABELS = {"paper": "as the paper", "none": "no reduction", "plausibility": "plausibility checks",
                "from-offline": "started from the offline-evolved automaton"}


def swarm_section() -> list[str]:
    name = "swarm_experiments.json"
    data = load(name)
    lines = ["## The swarm", "",
             "25 minutes × 20 robots per run, every robot starting from the hand-written automaton; "
             "intervals are percentile bootstraps over runs (the robots of one run share clones). The paper "
             "(Jasmine IIIp robots, 6 runs) reports more than 75 % of the unclustered robots with positive "
             "fitness, more than 33 % showing collision avoidance, and most robots clustered.", ""]
    body = []
    for key, s in data["summaries"].items():
        cells = [f"{pct(s[k])} ({pct(s[k + '_ci95'][0])} to {pct(s[k + '_ci95'][1])})"
                 for k in ("unclustered_positive_fitness", "collision_avoidance", "clustered")]
        body.append([SWARM_LABELS.get(key, key), str(s["runs"]), *cells, f"{s['mean_fitness']:.0f}",
                     f"{s['peak_ram']:.0f}"])
    lines += table(["experiment", "runs", "unclustered with positive fitness", "unclustered avoiding collisions",
                    "clustered at the end", "mean fitness", "peak RAM, bytes (mean of runs)"],
                   body, [":--", "---:", ":--", ":--", ":--", "---:", "---:"])
    lines += ["", "Differences of means (bootstrap 95 % intervals):", ""]
    body = [[k, *(f"{100 * c[m]['difference']:+.1f} points ({100 * c[m]['ci95'][0]:+.1f} to "
                  f"{100 * c[m]['ci95'][1]:+.1f})" for m in ("collision_avoidance", "clustered"))]
            for k, c in data["comparisons"].items()]
    lines += table(["comparison", "collision avoidance", "clustered"], body, [":--", ":--", ":--"])
    o = data["offline"]
    lines += ["", f"The offline GA ({o['generations']} generations × {o['population']} automata, each scored by a "
                  f"{o['minutes_per_evaluation']:g}-minute swarm of {o['robots']} robots running it) raised the "
                  f"swarm's fitness from {o['start_fitness']:.1f} to {o['best_fitness']:.1f} in {o['seconds']:.0f} s "
                  f"({o['best_states']} states, {o['best_bytes']} bytes).", "", source(name, data), ""]
    return lines


def upload_section() -> list[str]:
    name = "upload.json"
    data = load(name)
    lines = ["## Uploads over a noisy link", "",
             "512-byte phenomes uploaded through `SimulatedStation` on a pseudo-terminal, every frame in either "
             "direction corrupted (one bit flipped) with the given probability, with the bridge's retry "
             "settings (10 s at most per upload). After each upload the robot's phenome is checked: it must be "
             "the new one if the upload says installed, the old one if it says not, and one of the two if it "
             "says unconfirmed (time ran out after every chunk and an END went out: the robot's answer may be "
             "what was lost). Anything else counts as a wrong phenome held.", ""]
    body = [[pct(r["corruption"], 0), str(r["uploads"]), f"{r['installed']} ({pct(r['share_installed'])})",
             f"{r['unconfirmed']} ({r['unconfirmed_but_installed']})", str(r["wrong_phenome_held"]),
             f"{r['retransmissions_mean']:.2f}", f"{1000 * r['seconds_median']:.1f}",
             f"{1000 * r['seconds_p99']:.0f}"] for r in data["rows"]]
    lines += table(["corruption", "uploads", "installed", "unconfirmed (in fact installed)", "wrong phenome held",
                    "frames resent per upload", "median ms", "p99 ms"], body, ["---:"] * 8)
    return lines + ["", source(name, data), ""]


def results_md() -> str:
    lines = ["# Results", "",
             "Generated by `python bench/make_results.py` from the result files in `bench/results/`; do not "
             "edit. Each table names its file, the command that made it, the commit and the machine. "
             "Success rates carry 95 % Wilson intervals.", "",
             "## Evolution, seed by seed", "",
             "The sections down to the calibrated world's were measured in the uncalibrated symbolic world "
             "(the config's constants), before `reach` and the stack tasks loaded their calibration files. "
             "Each task evolved with seeds 1 to 10 (`grasp`: 1 to 6) at its default settings "
             "(`config/<task>.yaml`), each best FSA then re-tested on fresh scenarios from a random stream "
             "that evolution never draws from (`fsa-evolve report`, seed 1). Runs went two at a time on the two cores, beside other work, so "
             "the wall times are those of a busy machine.", ""]
    for task in SEEDS_TASKS:
        lines += seeds_section(task)
    lines += (reliability_section() + budgets_section() + reuse_section() + calibration_section() + shipped_section() + worlds_section() + odds_section() + ros_section()
              + swarm_section() + upload_section())
    return "\n".join(lines).rstrip() + "\n"


# --- performance.md -----------------------------------------------------------------------------


# The cost of one run, before and after the task defaults and stack's reuse of move_to_grasp:
# (task, what ran, result file, the commit to read it at when retired since (else None), variant).
COST = (("reach", "before: the defaults of then", "reliability-reach.json", None, "today"),
        ("reach", "the task's defaults", "reliability-reach-defaults.json", None, "defaults"),
        ("move_to_grasp", "the task's defaults", "reliability-move_to_grasp-defaults.json", None, "defaults"),
        ("stack_approach", "before: the defaults of then", "reliability-stack_approach.json", None, "today"),
        ("stack_approach", "the task's defaults", "reliability-stack_approach-defaults.json", None, "defaults"),
        ("stack", "before: the defaults of then, the reach FSA offered, 40 steps", "reliability-stack.json",
         "3f10bba", "today"),
        ("stack", "the task's defaults: the move_to_grasp FSA offered, 80 steps", "reliability-stack-budgets.json",
         None, "budget80"),
        ("stack_flat", "`strict_long`, 40 steps", "reliability-stack_flat-strict.json", None, "strict_long"),
        ("stack", "the task's defaults (seeds not used to choose its budget)", "reliability-stack-heldout.json", None,
         "defaults"),
        ("stack", "the task's defaults, a cap of 100 generations", "reliability-stack-cap100.json", None, "cap100"),
        ("stack_flat", "the task's defaults (80 steps), a cap of 100 generations", "reliability-stack_flat-cap100.json",
         None, "cap100"))


def load_at(commit: str, name: str) -> dict[str, Any]:
    """A result file as it was at ``commit`` (one retired since)."""
    shown = subprocess.run(["git", "show", f"{commit}:bench/results/{name}"], cwd=ROOT, capture_output=True, text=True)
    if shown.returncode:
        raise MissingResult(f"bench/results/{name} at {commit}: not in this clone's history")
    return json.loads(shown.stdout)


def cost_section() -> list[str]:
    lines = ["## The cost of evolution", "",
             "One run of `fsa-evolve evolve --task T --seed S`, on untuned seeds (`python bench/reliability.py T`), "
             "before and after the task defaults of today; an episode is one scenario of one evaluation "
             "(stop tests not counted). Runs went two at a time.", ""]
    body, cited = [], []
    for task, what, name, commit, key in COST:
        data = load_at(commit, name) if commit else load(name)
        v = data["variants"][key]
        rows = v["rows"]
        body.append([f"`{task}`", what, f"{data['seeds'][0]} to {data['seeds'][-1]}",
                     f"{v['reached']} of {len(rows)} at {pct(data['target'], 0)}",
                     f"{statistics.median(r['generations'] for r in rows):g}",
                     f"{statistics.mean(episodes(task, v, data)):,.0f}",
                     f"{statistics.mean(r['seconds'] for r in rows):.0f}", f"`{name}`" + (f" at {commit}" if commit else "")])
        cited.append(source(name if commit is None else f"{name}` as of {commit} (retired since, when `stack` "
                            f"stopped offering the reach FSA): `git show {commit}:bench/results/{name}", data))
    lines += table(["task", "settings", "seeds", "seeds at the target", "generations (median)", "episodes per run "
                    "(mean, thousands)", "wall s per run (mean)", "from"], body,
                   [":--", ":--", ":--", "---:", "---:", "---:", "---:", ":--"])
    return lines + [""] + [line for c in dict.fromkeys(cited) for line in (c, "")]


def startup_section() -> list[str]:
    data = load("startup.json")
    lines = ["## Start-up and exit", "",
             f"`python bench/bench_startup.py`: whole commands, from the process's start to its end (median of "
             f"{data['repeats']}, the commands interleaved); `python -c pass` is the interpreter alone, the floor "
             "on this machine (its start-up includes every `.pth` file of the environment). A light command "
             "imports neither numba, Drake, ROS, matplotlib, networkx nor Dask (a test checks); a command loads "
             "each when it uses it.", ""]
    body = [[f"`{r['command']}`", f"{r['median_s'] * 1000:.0f}", f"{r['min_s'] * 1000:.0f} to "
             f"{r['max_s'] * 1000:.0f}"] for r in data["commands"]]
    lines += table(["command", "ms (median)", "range, ms"], body, [":--", "---:", "---:"])
    e = data["evolve"]
    exits = [r["exit_s"] for r in e["runs"]]
    lines += ["", f"The exit of `{' '.join(e['argv'])}` (the original Graph-Evolve's run shape), from its last "
              f"line of output to the end of its process: median {e['exit_median_s'] * 1000:.0f} ms "
              f"({min(exits) * 1000:.0f} to {max(exits) * 1000:.0f} ms over {len(exits)} seeds; the whole "
              f"command {statistics.median(r['whole_s'] for r in e['runs']):.1f} s). The command line freezes "
              "the collector at its end, so the interpreter's collections at exit skip the objects the run "
              "made.", "", source("startup.json", data), ""]
    return lines


def performance_md() -> str:
    lines = ["# Performance", "",
             "Generated by `python bench/make_results.py` from the result files in `bench/results/`; do not "
             "edit. Wall-clock figures on a shared machine move between runs; each table names the run it "
             "comes from. None of them is asserted by a test.", ""]
    engine = load("engine.json")
    i = engine["interpreter"]
    lines += ["## Interpreter and GA", "", "`python bench/bench_engine.py`:", ""]
    body = [["evolved `grasp` FSA", f"{i['steps_per_s']:,.0f} steps/s", f"{i['episodes_per_s']:,.0f} episodes/s",
             f"{i['mean_steps']:.1f}"],
            ["random FSAs", f"{i['random_fsa_steps_per_s']:,.0f} steps/s",
             f"{i['random_fsa_episodes_per_s']:,.0f} episodes/s", f"{i['random_fsa_mean_steps']:.1f}"]]
    for r in engine["shipped"]:
        then = replaced_at({"commit": engine["commit"], "fsa": f"config/fsa/{r['task']}.yaml"})
        body.append([f"shipped `{r['task']}` FSA" + (f" (as at {then}, replaced since)" if then else ""),
                     f"{r['us_per_step']:.1f} µs/step", f"{r['episodes_per_s']:,.0f} episodes/s", f"{r['mean_steps']:.1f}"])
    lines += table(["interpreter", "speed", "episodes", "steps per episode"], body, [":--", "---:", "---:", "---:"])
    lines += ["", "The whole GA on `grasp` (population 100, breeding, evaluation and selection included):", ""]
    body = [[str(r["trials"]), str(r["workers"]), f"{r['evaluations_per_s']:,.0f}", f"{r['episodes_per_s']:,.0f}",
             pct(r["main_cpu_share"], 0)] for r in engine["ga"]]
    lines += table(["trials per evaluation", "workers", "evaluations/s", "episodes/s", "main process CPU"], body,
                   ["---:"] * 5)
    split = load("ga_split.json")
    runs = split["runs"]
    first = runs[0]
    lines += ["", f"Where an evaluation's time goes (`python bench/profile_ga.py`): task `stack` at the original "
                  f"Graph-Evolve's run shape (population {first['population']}, {first['generations']} generations, "
                  f"{first['trials']} trial per evaluation, no early stop, one process), each phase timed by "
                  "wrapping the functions that do it; µs per evaluation:", ""]
    names = {"breeding": "breeding (random genomes, crossover, mutation)", "conversion": "conversion (genome data, "
             "graph, FSA)", "compiling": "compiling the FSA", "scenario": "the trial's scenario", "episode": "the "
             "episode", "scoring": "scoring", "selection": "selection", "files": "run directory (statistics, best "
             "FSA, checkpoint)", "other": "other (statistics, jobs, the loop)"}
    body = [[names[k], *(f"{r['us_per_evaluation'][k]:.0f}" for r in runs)] for k in first["us_per_evaluation"]]
    body += [["**per evaluation**", *(f"**{sum(r['us_per_evaluation'].values()):.0f}**" for r in runs)],
             ["steps per episode", *(f"{r['mean_episode_steps']:.1f}" for r in runs)],
             ["episodes run per evaluation (a repeated FSA is evaluated once)",
              *(f"{r['episodes_per_evaluation']:.2f}" for r in runs)],
             ["the GA around the episodes, × the episodes", *(f"{r['overhead_over_episode']:.2f}" for r in runs)],
             ["evaluations/s, generations", *(f"{r['evaluations_per_s_generations']:,.0f}" for r in runs)],
             ["evaluations/s, whole command", *(f"{r['command_evaluations_per_s']:,.0f}" for r in runs)]]
    lines += table(["phase", *(f"seed {r['seed']}" for r in runs)], body, [":--"] + ["---:"] * len(runs))
    lines += ["", "The whole command includes start-up and the champion's confirmation on 500 trials.", "",
              source("ga_split.json", split)]
    c = engine["capacity"]
    lines += ["", f"Parallel capacity of the machine for this workload: {c['capacity']:.2f} cores of 2 (a batch "
                  f"alone {c['alone_s']:.2f} s, two at once {c['together_s']:.2f} s).", "",
              source("engine.json", engine), ""]
    lines += cost_section() + startup_section()
    drake = load("drake.json")
    lines += ["## Drake", "", "`python bench/bench_drake.py`: IK queries (collision-free, 2 mm, approach within "
              "0.2 rad, nominal pose and 12 restarts) at random points over the map's grid; simulations with "
              "lagged contact, IK paths included.", ""]
    body = [[f"IK, {mode.replace('_', ' ')}", f"median {r['median_ms']:.0f} ms, p95 {r['p95_ms']:.0f} ms",
             pct(r["reachable"], 0) + " reachable"] for mode, r in drake["ik"].items()]
    for key, label, verb in (("push", "push simulation", "succeeded"), ("grasp_place", "grasp and place", "stacked")):
        r = drake[key]
        body.append([label, f"{r['wall_per_sim_second']:.2f} wall s per simulated s", f"{r['succeeded']} of "
                     f"{r['runs']} {verb}"])
    lines += table(["measure", "figure", "outcome"], body, [":--", ":--", ":--"])
    odds = load("drake_odds.json")
    lines += ["", f"Validation wall time (2 workers), from the episodic Drake validations of the FSAs shipped at "
              f"{odds['commit'][:7]}:", ""]
    body = [[f"`{r['fsa']}`", r["odds"], str(r["trials"]), f"{r['wall_seconds']:.0f}",
             f"{r['wall_seconds'] / r['trials']:.2f}"] for r in odds["rows"]]
    lines += table(["FSA", "odds", "scenarios", "wall s", "s per scenario"], body,
                   [":--", ":--", "---:", "---:", "---:"])
    val = load("validate-reach-395.json")
    t = val["trial_wall_seconds"]
    lines += ["", f"`python bench/bench_validate.py`: the reach FSA shipped at {val['commit'][:7]} on {val['trials']} "
                  "scenarios, each run "
                  f"symbolically and in Drake, on {val['workers']} workers: {val['bench_wall_seconds']:.0f} s for the "
                  f"command, {sum(t):.0f} s of trials in all (median {t[len(t) // 2]:.1f} s, slowest {t[-1]:.1f} s); "
                  f"Drake {val['successes']}/{val['trials']}, symbolic {val['symbolic_successes']}/{val['trials']}, "
                  f"{len(val['disagreements'])} disagreements. A free worker takes the next trial at once (no "
                  "batches waiting for their slowest trial), and a path with a corner that IK cannot reach even "
                  "with collisions ignored is refused after that check, in milliseconds, where the full search "
                  "for a path takes seconds."]
    lines += ["", source("drake.json", drake), "", source("drake_odds.json", odds), "",
              source("validate-reach-395.json", val), ""]
    lines += ["## Calibration and validation in the continuous world", "",
              "`fsa-evolve calibrate` on 2 workers (the held-out check after it included), and the in-process "
              "half of `bench/three_worlds.py` (`fsa-evolve validate`, continuous world, 2 workers):", ""]
    from fsa_evolve.calibration import load_calibration

    body = []
    for name in CALIBRATIONS:
        prov = load_calibration(ROOT / "config" / "calibration" / f"{name}.yaml").provenance
        samples = sum(prov["samples"].values())
        held = prov["held_out"]
        body.append([f"`fsa-evolve calibrate --task {name if name == 'reach' else 'stack_approach'}`",
                     f"{samples} samples + {sum(held['samples'].values())} held out",
                     f"{prov['wall_seconds'] + held['wall_seconds']:.0f}",
                     f"{prov['wall_seconds'] / samples:.2f}"])
    for task in WORLDS_TASKS:
        data = load(f"worlds-{task}.json")
        drake = data["wall_seconds"]["drake"]
        body.append([f"validate `{data['fsa']}` in-process", f"{data['trials']} scenarios", f"{drake:.0f}",
                     f"{drake / data['trials']:.2f} per scenario"])
    lines += table(["what", "size", "wall s", "wall s per sample"], body, [":--", ":--", "---:", "---:"])
    lines += ["", *(f"*`config/calibration/{name}.yaml`: see its provenance.*" for name in CALIBRATIONS), ""]
    lines += ["## Through ROS", "", "`python bench/bench_ros.py`: a trial of the shipped FSAs through ROS on the "
              "simulated PR2 (2 robot loops, `--rate 4`) against the same trial in-process; the time in the "
              "skills, from the skill server's accounts: planning (IK in the skill server) and waiting on the "
              "arm, the gripper, the base and perception (the simulated robot's work and the messages).", ""]
    body = []
    for task in ROS_TASKS:
        data = load(f"ros-{task}.json")
        t = data["time_split"]
        k = t["by_kind_per_trial"]
        in_process = sum(data["drake_trial_wall_seconds"]) / data["trials"]
        body.append([f"`{task}`", f"{t['wall_per_trial']:.1f}", f"{in_process:.2f}", f"{t['sim_seconds_per_trial']:.1f}",
                     f"{k.get('plan', 0):.1f}", f"{k.get('arm', 0):.1f}", f"{k.get('gripper', 0):.1f}",
                     f"{k.get('base', 0):.1f}", f"{k.get('detect', 0):.1f}", f"{t['outside_skills_per_trial']:.1f}"])
    lines += table(["task", "wall s per trial, ROS", "in-process", "simulated s", "planning", "arm", "gripper",
                    "base", "perception", "outside skills"], body, [":--"] + ["---:"] * 9)
    lines.append("")
    for task in ROS_TASKS:
        lines += [source(f"ros-{task}.json", load(f"ros-{task}.json")), ""]
    swarm = load("swarm.json")
    lines += ["## The swarm simulator", "", "`python bench/bench_swarm.py`, one core, one on-line evolution run at "
              "the paper's density (the arena grows with the robots), with the arena's compiled kernels (the "
              "default) and with its numpy operations (the same runs, float for float). Neighbours come from "
              "all pairs below 64 robots and from a cell grid (numpy: a k-d tree) above:", ""]
    body = [[str(r["robots"]), f"{r['minutes']:g}", r["reduction"], r["kernels"],
             f"{r['arena_m'][0]:.2f} × {r['arena_m'][1]:.2f} m", f"{r['wall_s_median']:.2f}",
             f"{r['times_real_time']:,.0f}", f"{r['us_per_robot_tick']:.1f}"] for r in swarm["rows"]]
    lines += table(["robots", "minutes", "reduction", "kernels", "arena", "wall s (median)", "× real time",
                    "µs per robot and tick"], body, ["---:", "---:", ":--", ":--", ":--", "---:", "---:", "---:"])
    compiled = [r for r in swarm["rows"] if r["kernels"] == "compiled" and r["reduction"] == "none"]
    per = [r["us_per_robot_tick"] for r in compiled]
    lines += ["", f"With the compiled kernels the cost per robot and tick stays within {max(per) / min(per):.1f} × of "
              f"its smallest from {compiled[0]['robots']} to {compiled[-1]['robots']:,} robots; from a few hundred "
              "robots it is the robots' own work (stepping their automata, mutating, decoding new phenomes) "
              "more than the arena's, which is why numpy comes close there. The paper's study "
              f"at {swarm['study']['runs']} runs, `{swarm['study']['command']}` (2 workers, the whole command: "
              f"runs, collision-avoidance tests, figures, files), took {swarm['study']['wall_s']:.0f} s.", "",
              source("swarm.json", swarm), ""]
    upload = load("upload.json")
    lines += ["## Uploads", "", "Time per 512-byte upload through the simulated station (a pseudo-terminal: "
              "its own latency is well under a millisecond), from the reliability bench of "
              "[results.md](results.md):", ""]
    body = [[pct(r["corruption"], 0), f"{1000 * r['seconds_median']:.1f}", f"{1000 * r['seconds_p99']:.0f}",
             f"{1000 * r['seconds_max']:.0f}"] for r in upload["rows"]]
    lines += table(["corruption", "median ms", "p99 ms", "max ms"], body, ["---:"] * 4)
    lines += ["", source("upload.json", upload), ""]
    watch = load("watch.json")
    v, r, a = watch["viewer"], watch["replay"], watch["animation"]
    lines += ["## Watching", "", "`python bench/bench_watch.py`: the live viewer in headless Chromium watching "
              f"{v['runs']} runs of the shipped reach FSA ({v['steps']} steps, symbolic skills taking "
              f"{v['skill_delay_s']:g} s each); a 3-D replay; a swarm animation.", ""]
    body = [["viewer: an executive's step to the page's drawing",
             f"median {v['latency_ms_median']:.1f} ms, p95 {v['latency_ms_p95']:.1f} ms, max {v['latency_ms_max']:.0f} ms"],
            [f"replay of trial {r['trial']} of `{r['fsa']}` ({r['clips']} simulations, {r['animation_s']:g} s of animation)",
             f"{r['html_mb']:.1f} MB; validate with `--record` {r['validate_record_s']:.1f} s, without "
             f"{r['validate_plain_s']:.1f} s"],
            [f"`swarm --animate`, run 0 of {a['minutes']} min with {a['robots']} robots at {a['speed']}x "
             f"({a['frames']} frames)", f"{a['gif_mb']:.1f} MB; {a['swarm_animate_s']:.1f} s with the animation, "
             f"{a['swarm_s']:.1f} s without"]]
    lines += table(["what", "cost"], body, [":--", ":--"])
    lines += ["", source("watch.json", watch)]
    return "\n".join(lines).rstrip() + "\n"


DOCUMENTS = {"results.md": results_md, "performance.md": performance_md}


def readme_ros_line() -> str:
    """The README's figures of the shipped FSAs in the three worlds (``--check`` finds them there)."""
    parts = []
    for task in WORLDS_TASKS:
        data = load(f"worlds-{task}.json")
        w = data["worlds"]
        commit = replaced_at(data)
        parts.append(f"`{task}`{f' as shipped at {commit} (replaced since)' if commit else ''} on {data['trials']} scenarios (seed {data['seed']}) {pct(w['ros']['rate'])} through "
                     f"ROS, {pct(w['drake']['rate'])} in-process, {pct(w['symbolic']['rate'])} symbolic")
    return "; ".join(parts) + "."


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="compare instead of writing; exit 1 on a difference")
    args = parser.parse_args()
    try:
        made = {name: make() for name, make in DOCUMENTS.items()}
    except MissingResult as exc:
        print(f"make_results: error: {exc}", file=sys.stderr)
        return 2
    stale = [name for name, text in made.items()
             if not (DOCS / name).is_file() or (DOCS / name).read_text() != text]
    line = readme_ros_line()
    readme = " ".join((DOCS.parent / "README.md").read_text().split())
    if line not in readme:
        print(f"README.md does not say, as bench/results/ gives: {line}")
    if args.check:
        for name in stale:
            print(f"docs/{name} differs from what bench/results/ gives: run python bench/make_results.py")
        return 1 if stale or line not in readme else 0
    for name, text in made.items():
        write_atomic(DOCS / name, text)
        print(f"wrote docs/{name}")
    return 0 if line in readme else 1


if __name__ == "__main__":
    sys.exit(main())
