"""The ``fsa-evolve`` command line: evolve, evaluate, show, tasks, validate, calibrate, report,
reachability, and the swarm's swarm, swarm-offline and phenome (in ``fsa_evolve.swarm.cli``).

Every bad argument or file, and every file that cannot be read or written, ends in one line
on stderr and exit status 2; Ctrl-C ends an evolution with status 130 and its last
checkpoint intact.
"""

from __future__ import annotations

import argparse
import gc
import importlib.util
import json
import os
import signal
import sys
import threading
import time
from pathlib import Path
from typing import TYPE_CHECKING, NoReturn, Sequence

from fsa_evolve import __version__
from fsa_evolve.errors import FsaEvolveError, InputError
from fsa_evolve.swarm import cli as swarm_cli
from fsa_evolve.tasks import DEFAULT_TASK

if TYPE_CHECKING:
    from fsa_evolve.config import EvolutionConfig
    from fsa_evolve.runtime import Plan
    from fsa_evolve.skills import SkillSpec
    from fsa_evolve.tasks import Task

# A command imports what it runs when it runs (the GA, Drake, ROS, plots, the swarm's kernels),
# so that --help and the light commands start at once.

EXIT_USAGE = 2
EXIT_INTERRUPTED = 130


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message} (see --help)\n")


def _whole_number(minimum: int, meaning: str):
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"{value} is {meaning}")
        return value

    return parse


_positive = _whole_number(1, "below 1")


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not value > 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"{value} is not a number above 0")
    return value


def _workers(text: str) -> int | str:
    from fsa_evolve.executors import parse_workers

    try:
        return parse_workers(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _add_workers(p: argparse.ArgumentParser, what: str = "evaluation processes") -> None:
    p.add_argument("--workers", type=_workers, default=1,
                   help=f"{what}; default 1; local:N for a Dask LocalCluster of N workers")
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="run the jobs on this Dask cluster instead")


_seed = _whole_number(0, "negative; seeds are 0 or more")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="fsa-evolve", description="Evolve finite state automata of robot skills.")
    parser.add_argument("--version", action="version", version=f"fsa-evolve {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("evolve", help="evolve an FSA for a task")
    p.add_argument("--task", default=DEFAULT_TASK, help=f"task name (see 'fsa-evolve tasks'); default {DEFAULT_TASK}")
    p.add_argument("--seed", type=_seed, default=1, help="the one seed that decides the run; default 1")
    p.add_argument("--generations", type=_positive, help="generation cap")
    p.add_argument("--population", type=_positive, help="individuals per generation")
    p.add_argument("--trials", type=_positive, help="scenarios per evaluation")
    _add_workers(p)
    p.add_argument("--config", help="YAML file of evolution settings (see config/)")
    p.add_argument("--out", help="run directory; default a new runs/<task>-s<seed>-NNN")
    p.add_argument("--resume", action="store_true", help="continue the run in --out from its checkpoint")
    p.add_argument("--ros", action="store_true",
                   help="also publish progress on ~status (fsa_evolve/EvolutionStatus); needs a ROS master")

    p = sub.add_parser("evaluate", help="success rate of an FSA file on fresh scenarios")
    p.add_argument("fsa", help="FSA parameter file (YAML)")
    p.add_argument("--task", help="task; default the file's own")
    p.add_argument("--trials", type=_positive, default=200, help="scenarios; default 200")
    p.add_argument("--seed", type=_seed, default=1, help="seed of the scenarios; default 1")
    p.add_argument("--budget", type=_positive, help="steps per episode; default the task's")
    _add_workers(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")

    p = sub.add_parser("show", help="print or draw an FSA file")
    p.add_argument("fsa", help="FSA parameter file (YAML)")
    p.add_argument("--task", help="task whose skills the file uses; default the file's own")
    group = p.add_mutually_exclusive_group()
    group.add_argument("--dot", action="store_true", help="print Graphviz DOT")
    group.add_argument("--png", metavar="OUT", help="draw to a PNG file")
    group.add_argument("--svg", metavar="OUT", help="draw to an SVG file")

    p = sub.add_parser("tasks", help="list the tasks and their skills")
    p.add_argument("--task", action="append", metavar="TASK",
                   help="list only this task (a built-in name or package.module:factory); may be repeated")

    p = sub.add_parser("new-task", help="write a catkin package for a task of one's own: task, skill server, "
                                        "FSA file, launch file and a test")
    p.add_argument("name", help="the package's name, also its Python module's (lowercase, digits, _)")
    p.add_argument("dir", nargs="?", help="folder to write it in (new or empty); default ./NAME")

    p = sub.add_parser("validate", help="run an FSA in a Drake simulation of the PR2 beside the symbolic simulator")
    p.add_argument("fsa", help="FSA parameter file (YAML)")
    p.add_argument("--task", help="task; default the file's own")
    p.add_argument("--trials", type=_positive, default=20, help="scenarios; default 20")
    p.add_argument("--seed", type=_seed, default=1, help="seed of the scenarios; default 1")
    p.add_argument("--budget", type=_positive, help="steps per episode; default the task's")
    p.add_argument("--world", choices=("continuous", "episodic"), default=None,
                   help="continuous (default): each trial is one simulation of the PR2, the robot's skills "
                        "driving it as through ROS, whatever a skill does to the objects stays for the next; "
                        "episodic: each push, grasp and place a fresh scene with every object standing upright "
                        "where it was (leaves out knocked-over objects, the arm's pose between skills and the "
                        "robot's own judging of a push)")
    p.add_argument("--odds", choices=("symbolic", "none"), default=None,
                   help="with --world episodic: symbolic (default): push, grasp and place first draw the symbolic "
                        "world's odds (0.9, 0.6, 0.8), as evolution saw them; none: physics alone decides")
    _add_workers(p, "simulation processes (with --backend ros: robot loops, each with its own roscore)")
    p.add_argument("--backend", choices=("drake", "ros"), default="drake",
                   help="drake (default): Drake-backed skills in-process, beside the symbolic simulator; ros: the "
                        "executive runs the FSA through ROS, its skills driving the simulated PR2 through the "
                        "robot's interfaces")
    p.add_argument("--compare", choices=("drake",),
                   help="with --backend ros: run the in-process Drake backend (--world) on the same scenarios too "
                        "and list where they disagree")
    p.add_argument("--rate", type=_positive_float,
                   help="with --backend ros: simulated seconds per second of the simulated robot; default 4")
    p.add_argument("--record", metavar="DIR", help="save PNG strips and a 3-D replay (DIR/trialNNN/replay.html) "
                   "of the Drake simulations of the first trials")
    p.add_argument("--record-trials", type=_positive, default=1, metavar="N",
                   help="how many trials --record draws; default 1")
    p.add_argument("--json", action="store_true", help="print one JSON object")

    p = sub.add_parser("calibrate", help="measure the symbolic world's odds in the continuous Drake world")
    p.add_argument("--task", default=DEFAULT_TASK, help=f"task whose world is calibrated; default {DEFAULT_TASK}")
    p.add_argument("--samples", type=_positive, default=300, help="samples per skill; default 300")
    p.add_argument("--skills", help="comma-separated, of push and grasp (a grasp that lifts is followed by a "
                                    "place); default the ones the task's FSAs can run")
    p.add_argument("--seed", type=_seed, default=1, help="seed of the sampled states; default 1")
    p.add_argument("--out", help="calibration file to write (YAML); default the one the task's world loads")
    p.add_argument("--check", type=_whole_number(0, "negative"), default=100, metavar="N",
                   help="held-out samples per skill on which the calibrated world is compared with the physics "
                        "afterwards; default 100, 0 skips")
    p.add_argument("--records", metavar="FILE", help="also write every sample's attempts, one JSON object per line")
    _add_workers(p, "simulation processes")
    p.add_argument("--json", action="store_true", help="print the calibration as one JSON object")

    p = sub.add_parser("report", help="figures and tables of finished runs (many seeds, any tasks)")
    p.add_argument("runs", nargs="+", metavar="RUN_DIR", help="run directories written by 'evolve'")
    p.add_argument("--out", required=True, help="folder for the PNG figures, summary.md and report.json")
    p.add_argument("--trials", type=_positive, default=395, help="fresh symbolic scenarios per FSA; default 395")
    p.add_argument("--drake", type=_whole_number(0, "negative"), default=0, metavar="N",
                   help="also validate each best FSA on N Drake scenarios; default 0 (use validation.json if any)")
    p.add_argument("--seed", type=_seed, default=1, help="seed of the test scenarios; default 1")
    _add_workers(p)

    p = sub.add_parser("reachability", help="build the PR2 reachability map with Drake IK")
    p.add_argument("--out", required=True, help="map file to write (.npz)")
    p.add_argument("--step", type=float, default=0.025, help="grid step in metres; default 0.025")
    p.add_argument("--workers", type=_positive, default=1, help="IK processes; default 1")
    p.add_argument("--check", type=_whole_number(0, "negative"), default=300, metavar="N",
                   help="held-out points to compare with direct IK afterwards; default 300, 0 skips")
    swarm_cli.add_parsers(sub, _positive, _seed, _add_workers)
    return parser


def _strip_ros_args(argv: Sequence[str]) -> list[str]:
    # rosrun and roslaunch append remappings such as __name:=evolve; they are not ours.
    return [arg for arg in argv if ":=" not in arg]


def _guard_main_script() -> None:
    """Let worker processes start from a two-line script (scripts/evolve.py).

    Forkserver and spawn workers re-run the parent's ``__main__`` by path unless it was
    imported by module name, and a shim has no ``if __name__ == "__main__"`` guard. Naming
    this module as the main one makes workers import it instead, which runs nothing.
    """
    main_module = sys.modules.get("__main__")
    if main_module is not None and getattr(main_module, "__spec__", None) is None \
            and getattr(main_module, "__file__", None):
        main_module.__spec__ = importlib.util.find_spec(__name__)


INTERRUPTED = threading.Event()  # a Ctrl-C or SIGTERM came


def _interrupt(signum: int, frame: object) -> None:
    """Ctrl-C and SIGTERM: noted, then raised. The note outlives a KeyboardInterrupt that lands
    in a finalizer (a generator closed by the collector, a ``__del__``), where Python prints and
    drops it: an evolution then stops at its next generation all the same."""
    INTERRUPTED.set()
    raise KeyboardInterrupt


def main(argv: Sequence[str] | None = None) -> int:
    """The command line ``argv`` (default ``sys.argv[1:]``, and then this process is the command's
    own: it ends without collecting the objects the command made)."""
    return _command((), argv)


def _command(verb: tuple[str, ...], argv: Sequence[str] | None) -> int:
    try:
        return _run([*verb, *(sys.argv[1:] if argv is None else argv)])
    finally:
        if argv is None:
            # At exit the interpreter collects every tracked object, several times over: after an
            # evolution, hundreds of thousands of them, most of a second. Frozen, it skips them.
            gc.freeze()


def _run(argv: Sequence[str]) -> int:
    _guard_main_script()
    args = build_parser().parse_args(_strip_ros_args(argv))
    if threading.current_thread() is threading.main_thread():
        INTERRUPTED.clear()
        signal.signal(signal.SIGTERM, _interrupt)  # a kill stops a run as Ctrl-C does: checkpoint kept, workers gone
        signal.signal(signal.SIGINT, _interrupt)
    try:
        return {"evolve": cmd_evolve, "evaluate": cmd_evaluate, "show": cmd_show,
                "tasks": cmd_tasks, "new-task": cmd_new_task, "reachability": cmd_reachability, "validate": cmd_validate,
                "calibrate": cmd_calibrate,
                "report": cmd_report, **swarm_cli.COMMANDS}[args.command](args)
    except FsaEvolveError as exc:
        print(f"fsa-evolve: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except OSError as exc:  # a path that is a file, a folder that may not be written, a full disk
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"fsa-evolve: error: {where}{exc.strerror or exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print(f"\nfsa-evolve {args.command}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED


def evolve_main(argv: Sequence[str] | None = None) -> int:
    """``rosrun fsa_evolve evolve.py ARGS`` is ``fsa-evolve evolve ARGS``."""
    return _command(("evolve",), argv)


def report_main(argv: Sequence[str] | None = None) -> int:
    """``rosrun fsa_evolve report.py ARGS`` is ``fsa-evolve report ARGS``."""
    return _command(("report",), argv)


def validate_main(argv: Sequence[str] | None = None) -> int:
    """``rosrun fsa_evolve validate.py ARGS`` is ``fsa-evolve validate ARGS``."""
    return _command(("validate",), argv)


# --- evolve -----------------------------------------------------------------------------------


def resolve_config(task: Task, args: argparse.Namespace) -> EvolutionConfig:
    from fsa_evolve.config import load_config_file, make_config

    config = make_config(task.defaults, source=f"task '{task.name}' defaults")
    if args.config:
        config = load_config_file(args.config, base=config)
    for key in ("generations", "population", "trials"):
        value = getattr(args, key)
        if value is not None:
            config = make_config({key: value}, source=f"--{key}", base=config)
    return config


def cmd_evolve(args: argparse.Namespace) -> int:
    from fsa_evolve import rundir
    from fsa_evolve.checkpoint import load_checkpoint
    from fsa_evolve.engine import Engine
    from fsa_evolve.executors import make_executor
    from fsa_evolve.reporters import StopWhenInterrupted
    from fsa_evolve.tasks import get_task

    task = get_task(args.task)
    config = resolve_config(task, args)
    if args.resume and not args.out:
        raise InputError("--resume", "name the run directory to continue with --out")
    out = Path(args.out) if args.out else rundir.new_run_dir(task.name, args.seed)
    rundir.prepare(out, resume=args.resume)
    with rundir.claimed(out):
        checkpoint = rundir.prepare(out, resume=args.resume)
        with make_executor(args.workers, getattr(args, 'scheduler', None)) as executor:
            engine = Engine(task, config, seed=args.seed, executor=executor)
            state = load_checkpoint(checkpoint, run=engine.identity, specs=engine.specs) if args.resume else None
            clock = rundir.attach(engine, out, progress=True)
            engine.reporters.append(StopWhenInterrupted(INTERRUPTED))
            if args.ros:
                from fsa_evolve.ros.status import RosStatusReporter

                engine.reporters.append(RosStatusReporter(task=task.name, seed=args.seed,
                                                          generations=config.generations,
                                                          population=config.population, specs=task.all_skills.specs))
            try:
                result = engine.run(state)
            except KeyboardInterrupt:
                print(f"\nfsa-evolve: interrupted; the last checkpoint is {checkpoint}. Continue with the "
                      f"same arguments and --out {out} --resume", file=sys.stderr)
                return EXIT_INTERRUPTED
            seconds = clock.seconds()
        summary, pictures = rundir.finish(out, task, result, seconds, resumed=args.resume, seconds_before=clock.before)
    c = summary["confirmation"]
    low, high = c["success_rate_ci95"]
    best = out / "best.yaml"
    print(f"evolved an FSA for task '{task.name}': {result.generations} generations "
          f"(stopped: {result.stop_reason}), {result.evaluations} evaluations, {seconds:.1f} s")
    if c["successes"]:
        print(f"confirmed on {c['trials']} fresh scenarios: {c['success_rate']:.0%} success "
              f"(95 % CI {low:.0%} to {high:.0%}), {len(result.best)} states")
    else:
        print(f"not confirmed: the best FSA ({len(result.best)} states) succeeded on none of {c['trials']} fresh "
              f"scenarios (95 % CI {low:.0%} to {high:.0%}); more generations or a larger population may find "
              "one", file=sys.stderr)
    t = summary.get("stop_test")
    if t is not None and result.stop_reason == "target":
        print(f"stop test: {t['successes']}/{t['trials']} fresh scenarios; an FSA at {t['floor']:.0%} success or "
              f"worse does this well with a chance of {t['p_value']:.2g} (passing needed {t['level']:.3g})")
    print(f"  FSA file:    {best}")
    print(f"  statistics:  {out / 'stats.jsonl'}")
    print(f"  pictures:    {', '.join(str(p) for p in pictures)}")
    print("next:")
    print(f"  fsa-evolve show {best}             # print it (--png FILE draws it)")
    print(f"  fsa-evolve evaluate {best} --trials 500")
    print(f"  roslaunch fsa_evolve executive.launch fsa:={best.resolve()} task:={task.name}"
          "   # run it on the executive against symbolic skill servers")
    return 0 if c["successes"] else 1


# --- evaluate, show, tasks --------------------------------------------------------------------


def _plan(document: dict, path: str, specs: dict[str, SkillSpec]) -> Plan:
    from fsa_evolve.runtime import load_plan

    return load_plan(document, specs, source=path, base=Path(path).resolve().parent)


def _load(path: str, task_name: str | None) -> tuple[Task, Plan]:
    """The file's task and plan: its FSA checked against every skill of the task's world, with
    the files its ``fsa:`` states run."""
    from fsa_evolve.fsa_io import read_fsa_document
    from fsa_evolve.tasks import file_task

    document = read_fsa_document(path)
    task = file_task(document, path, task_name)
    return task, _plan(document, path, task.all_skills.specs)


def cmd_evaluate(args: argparse.Namespace) -> int:
    from fsa_evolve.config import make_config
    from fsa_evolve.evaluation import evaluate_fsa
    from fsa_evolve.executors import make_executor

    task, fsa = _load(args.fsa, args.task)
    budget = args.budget or make_config(task.defaults, source=f"task '{task.name}'").budget
    with make_executor(args.workers, getattr(args, 'scheduler', None)) as executor:
        summary = evaluate_fsa(task, fsa, trials=args.trials, seed=args.seed, budget=budget, executor=executor)
    summary = {"fsa": args.fsa, "task": task.name, "seed": args.seed, "budget": budget, **summary}
    if args.json:
        print(json.dumps(summary))
        return 0
    low, high = summary["success_rate_ci95"]
    print(f"{args.fsa} on task '{task.name}', {summary['trials']} scenarios (seed {args.seed}):")
    print(f"  success rate  {summary['success_rate']:.1%} ({summary['successes']}/{summary['trials']}), "
          f"95 % CI {low:.1%} to {high:.1%}")
    print(f"  mean fitness  {summary['mean_fitness']:.4f} (0 is a clean success; lower is better)")
    print(f"  mean steps    {summary['mean_steps']:.1f} of {budget}")
    print("  outcomes      " + ", ".join(f"{k} {v}" for k, v in summary["outcomes"].items()))
    return 0


def _declared_specs(document: dict) -> dict[str, SkillSpec]:
    """The skills as an FSA file itself shows them (the outcomes its states bind, as many
    parameters in [0, 1] as they hold), for drawing a file whose task is not at hand."""
    from fsa_evolve.skills import ParamSpec, SkillSpec

    specs: dict[str, SkillSpec] = {}
    states = document.get("states")
    for body in (states.values() if isinstance(states, dict) else ()):
        if not isinstance(body, dict) or not isinstance(body.get("skill"), str) or body["skill"] in specs:
            continue
        outcomes = tuple(body.get("transitions") or ()) if isinstance(body.get("transitions"), dict) else ()
        params = body.get("params") if isinstance(body.get("params"), list) else []
        if outcomes and all(isinstance(o, str) for o in outcomes):
            try:
                specs[body["skill"]] = SkillSpec(body["skill"], outcomes,
                                                 tuple(ParamSpec(f"p{i}", 0.0, 1.0) for i in range(len(params))))
            except ValueError:  # a name no skill may have: parse_fsa names it as the file's error
                continue
    return specs


def cmd_show(args: argparse.Namespace) -> int:
    from fsa_evolve.draw import describe_params, render, to_dot
    from fsa_evolve.fsa_io import read_fsa_document
    from fsa_evolve.tasks import file_task

    document = read_fsa_document(args.fsa)
    try:
        task = file_task(document, args.fsa, args.task)
    except InputError as exc:
        if args.task or not isinstance(document.get("task"), str):
            raise
        # The file's own task cannot be had here: draw the file from its own declarations.
        print(f"fsa-evolve: note: {exc}; parameters are shown as stored, in [0, 1]", file=sys.stderr)
        plan, about = _plan(document, args.fsa, _declared_specs(document)), \
            f"task '{document['task']}' (not available here)"
    else:
        plan, about = _plan(document, args.fsa, task.all_skills.specs), f"task '{task.name}'"
    fsa, specs = plan.fsa, plan.specs
    if args.dot:
        print(to_dot(fsa, specs), end="")
        return 0
    if args.png or args.svg:
        out = render(to_dot(fsa, specs, title=Path(args.fsa).name), args.png or args.svg)
        print(f"wrote {out}")
        return 0
    print(f"{args.fsa}: {about}, {len(fsa)} states, start {fsa.start}, "
          f"outcomes {', '.join(fsa.outcomes)}")
    for state in fsa.states:
        params = ", ".join(describe_params(state.params, specs[state.skill], limit=4))
        print(f"  {state.name}  [{state.skill}{': ' + params if params else ''}]")
        for outcome, target in state.transitions:
            print(f"      {outcome} -> {target}")
    return 0


def cmd_tasks(args: argparse.Namespace) -> int:
    from fsa_evolve.tasks import get_task, task_names

    for name in args.task or task_names():
        task = get_task(name)
        print(f"{name}: {task.description}")
        print(f"  machine outcomes: {', '.join(task.outcomes)} (and timeout)")
        for spec in task.library.specs.values():
            if spec.n_params > 6 and len({(p.lo, p.hi) for p in spec.params}) == 1:  # a network's weights
                first, last = spec.params[0], spec.params[-1]
                params = f"{spec.n_params} weights {first.name}..{last.name}, each {first.lo:g}..{first.hi:g}"
            else:
                params = ", ".join(f"{p.name} {p.lo:g}..{p.hi:g}{(' ' + p.unit) if p.unit else ''}"
                                   for p in spec.params)
            print(f"  {spec.name}: outcomes {', '.join(spec.outcomes)}" + (f"; params {params}" if params else ""))
    return 0



def cmd_new_task(args: argparse.Namespace) -> int:
    from fsa_evolve.scaffold import new_task

    target = Path(args.dir or args.name)
    written = new_task(args.name, target)
    print(f"new-task: wrote the package {args.name} in {target}/ ({len(written)} files):")
    for path in written:
        print(f"  {path}")
    print("next:")
    print(f"  cd {target} && PYTHONPATH=src fsa-evolve tasks --task {args.name}:make_task")
    print(f"  PYTHONPATH=src python -m pytest test            # evolves the task and runs fsa/{args.name}.yaml")
    print(f"  roslaunch {args.name} {args.name}.launch         # in a catkin workspace, built and sourced")
    return 0


def _validate_ros(args: argparse.Namespace, task: Task, fsa: Plan, budget: int) -> int:
    from fsa_evolve.executors import make_executor

    if args.record:
        raise InputError("--record", "not with --backend ros (record the Drake backend's trials)")
    if not isinstance(args.workers, int) or args.scheduler:
        raise InputError("--scheduler" if args.scheduler else "--workers",
                         "with --backend ros: a number of robot loops on this machine")
    from fsa_evolve.progress import progress_bar

    from fsa_evolve.ros.validate import validate_ros

    world = args.world or "continuous"
    if (args.world or args.odds) and not args.compare:
        raise InputError("--world" if args.world else "--odds", "with --backend ros: only beside --compare drake")
    if args.odds and world != "episodic":
        raise InputError("--odds", "only with --world episodic (the continuous world is physics alone)")
    odds = args.odds or "none"
    args.rate = args.rate or 4.0
    with progress_bar("validate (ros)", "trial", total=args.trials) as bar, \
            make_executor(args.workers if args.compare else 1) as executor:
        def progress(done: int, total: int) -> None:
            bar.update(done - bar.n)

        report = validate_ros(task, args.fsa, fsa, trials=args.trials, seed=args.seed, budget=budget,
                              workers=args.workers, rate=args.rate, compare=executor if args.compare else None,
                              world=world, odds=odds, progress=progress)
    report = {"fsa": args.fsa, **report}
    if args.json:
        print(json.dumps(report))
        return 0
    n = report["trials"]
    low, high = report["success_rate_ci95"]
    outcomes = ", ".join(f"{k} {v}" for k, v in report["outcomes"].items())
    print(f"{args.fsa} on task '{task.name}' through ROS, {n} scenarios (seed {args.seed}), "
          f"{report['ros_wall_seconds']:.0f} s on {report['workers']} robot loop(s) at rate {args.rate:g}:")
    print(f"  ros       {report['success_rate']:.1%} ({report['successes']}/{n}), 95 % CI {low:.1%} to {high:.1%}; "
          f"outcomes {outcomes}")
    if args.compare:
        low, high = report["drake_success_rate_ci95"]
        outcomes = ", ".join(f"{k} {v}" for k, v in report["drake_outcomes"].items())
        print(f"  drake     {report['drake_success_rate']:.1%} ({report['drake_successes']}/{n}), 95 % CI "
              f"{low:.1%} to {high:.1%}; outcomes {outcomes} ({world} world"
              + (f", odds {odds})" if world == "episodic" else ")"))
        disagreements = report["disagreements"]
        print(f"  the backends disagree on {len(disagreements)} of {n} scenarios" + (":" if disagreements else ""))
        for d in disagreements[:10]:
            winner = "ros" if d["ros"] else "drake"
            last = d["ros_events"][-1] if d["ros_events"] else d["ros_reason"] or "no robot event"
            print(f"    trial {d['trial']}: only {winner} succeeded; the robot's last event: {last}")
        if len(disagreements) > 10:
            print(f"    ... {len(disagreements) - 10} more (see --json)")
    return 0


def cmd_reachability(args: argparse.Namespace) -> int:
    from fsa_evolve.executors import make_executor

    if not 0.005 <= args.step <= 0.5:
        raise InputError("--step", f"{args.step} m is outside 0.005 .. 0.5")
    if not args.out.endswith(".npz"):
        raise InputError("--out", f"{args.out}: a reachability map is written as .npz")
    from fsa_evolve.progress import progress_bar

    from fsa_evolve.drake.reachability import build_map, check_map

    with make_executor(args.workers, getattr(args, 'scheduler', None)) as executor:
        started = time.perf_counter()
        with progress_bar("reachability", "row") as bar:
            def progress(done: int, total: int) -> None:
                bar.total = total
                bar.update(done - bar.n)

            rmap = build_map(executor=executor, step=args.step, progress=progress)
        seconds = time.perf_counter() - started
        rmap.meta["build_seconds"] = round(seconds, 1)
        rmap.meta["build_workers"] = args.workers
        report = check_map(rmap, executor=executor, points=args.check) if args.check else None
    if report:
        rmap.meta["check"] = report
    rmap.save(args.out)
    cells = sum(grid.size for grid in rmap.grids.values()) + rmap.top_down.size
    print(f"wrote {args.out}: {len(rmap.xs)} x {len(rmap.ys)} cells of {args.step} m, {len(rmap.grids)} modes "
          f"and {len(rmap.zs)} top-down layers, {cells} IK queries in {seconds:.1f} s on {args.workers} worker(s)")
    fractions = {**{mode: grid.mean() for mode, grid in rmap.grids.items()}, "top_down": rmap.top_down.mean()}
    for mode, fraction in fractions.items():
        line = f"  {mode:<11} reachable in {fraction:.0%} of the grid"
        if report:
            line += f"; agrees with direct IK on {report[mode]['agreement']:.1%} of {args.check} held-out points"
        print(line)
    return 0


def cmd_validate(args: argparse.Namespace) -> int:
    from fsa_evolve.atomic import write_atomic
    from fsa_evolve.config import make_config
    from fsa_evolve.executors import make_executor

    task, fsa = _load(args.fsa, args.task)
    budget = args.budget or make_config(task.defaults, source=f"task '{task.name}'").budget
    from fsa_evolve.drake.validate import factory, validate

    factory(task)  # a task without a Drake backend fails here, before any process starts
    if args.backend == "ros":
        return _validate_ros(args, task, fsa, budget)
    if args.compare or args.rate is not None:
        raise InputError("--compare" if args.compare else "--rate", "only with --backend ros")
    args.world = args.world or "continuous"
    if args.odds and args.world != "episodic":
        raise InputError("--odds", "only with --world episodic (the continuous world is physics alone)")
    args.odds = args.odds or "symbolic"
    if args.record:
        from fsa_evolve.drake.replay import meshcat_allowed

        Path(args.record).mkdir(parents=True, exist_ok=True)
        if not meshcat_allowed():
            print(f"validate: --record: PNG strips only, no 3-D replays: DRAKE_ALLOW_NETWORK="
                  f"{os.environ['DRAKE_ALLOW_NETWORK']} refuses Meshcat (DRAKE_ALLOW_NETWORK=meshcat allows it)",
                  file=sys.stderr)
    from fsa_evolve.progress import progress_bar

    with make_executor(args.workers, getattr(args, 'scheduler', None)) as executor, \
            progress_bar("validate", "trial", total=args.trials) as bar:
        def progress(done: int, total: int) -> None:
            bar.update(done - bar.n)

        report = validate(task, fsa, trials=args.trials, seed=args.seed, budget=budget, executor=executor,
                          record=args.record, record_trials=args.record_trials, progress=progress,
                          odds=args.odds, world=args.world)
    report = {"fsa": args.fsa, "backend": "drake", **report}
    if args.record:
        write_atomic(Path(args.record) / "validation.json", json.dumps(report, indent=1) + "\n")
    if args.json:
        print(json.dumps(report))
        return 0
    n = report["trials"]
    world = f"{args.world} world" + (f", odds {args.odds}" if args.world == "episodic" else "")
    print(f"{args.fsa} on task '{task.name}', {n} scenarios (seed {args.seed}, {world}), "
          f"{report['wall_seconds']:.0f} s on {report['workers']} worker(s):")
    for label, prefix in (("drake", ""), ("symbolic", "symbolic_")):
        low, high = report[f"{prefix}success_rate_ci95"]
        outcomes = ", ".join(f"{k} {v}" for k, v in report[f"{prefix}outcomes"].items())
        print(f"  {label:<9} {report[f'{prefix}success_rate']:.1%} ({report[f'{prefix}successes']}/{n}), "
              f"95 % CI {low:.1%} to {high:.1%}; outcomes {outcomes}")
    disagreements = report["disagreements"]
    print(f"  the backends disagree on {len(disagreements)} of {n} scenarios"
          + (":" if disagreements else ""))
    for d in disagreements[:10]:
        winner = "drake" if d["drake"] else "symbolic"
        last = d["drake_physics"][-1] if d["drake_physics"] else "no physics step"
        print(f"    trial {d['trial']}: only {winner} succeeded; drake's last physics: {last}")
    if len(disagreements) > 10:
        print(f"    ... {len(disagreements) - 10} more (see --json)")
    if args.record:
        print(f"  pictures and the full report: {args.record}/")
    return 0


def _writable(flag: str, path: str | Path) -> None:
    """A one-line error now if ``path`` cannot be written later (a folder, or its folder unmakeable)."""
    path = Path(path)
    if path.is_dir():
        raise InputError(flag, f"{path} is a folder, not a file")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(flag, f"{path}: cannot make its folder ({exc.strerror})") from None
    if not os.access(path.parent, os.W_OK):
        raise InputError(flag, f"{path}: {path.parent} is not writable")


def cmd_calibrate(args: argparse.Namespace) -> int:
    from fsa_evolve.executors import make_executor
    from fsa_evolve.tasks import get_task

    import dataclasses
    import platform
    import shlex

    task = get_task(args.task)
    from fsa_evolve.drake.validate import factory

    make = factory(task)
    out = args.out or make.calibration
    if out is None:
        raise InputError("--out", f"task '{task.name}' loads no calibration file: name the file to write")
    if not str(out).endswith((".yaml", ".yml")):
        raise InputError("--out", f"{out}: a calibration file is written as .yaml")
    _writable("--out", out)  # before the run, not after its minutes of simulation
    if args.records:
        _writable("--records", args.records)
    from fsa_evolve.progress import progress_bar

    from fsa_evolve.drake.calibrate import calibrate

    skills = [name.strip() for name in args.skills.split(",")] if args.skills else None
    with make_executor(args.workers, getattr(args, 'scheduler', None)) as executor, \
            progress_bar("calibrate", "sample") as bar:
        def progress(done: int, total: int) -> None:
            bar.total = total
            bar.update(done - bar.n)

        calibration, records = calibrate(task, samples=args.samples, seed=args.seed, executor=executor, skills=skills,
                                   check=args.check, progress=progress)
    command = shlex.join(["fsa-evolve", "calibrate", "--task", task.name, "--samples", str(args.samples),
                          "--seed", str(args.seed), "--check", str(args.check),
                          *(["--skills", args.skills] if args.skills else [])])
    calibration = dataclasses.replace(calibration, provenance={
        "command": command, "package_version": __version__, "date": time.strftime("%Y-%m-%d"),
        "machine": f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores",
        **calibration.provenance})
    calibration.check(f"--samples {args.samples}")  # a file that would not load is not written
    header = (f"# The symbolic world of task '{task.name}', measured in the continuous Drake world: "
              f"{command}\n# Each odd: successes of trials, the rate and its 95 % Wilson interval "
              "(fsa_evolve.calibration says what each counts).\n")
    calibration.save(out, header)
    if args.records:
        from fsa_evolve.atomic import write_atomic

        write_atomic(args.records, "".join(json.dumps(r) + "\n" for r in records))
    if args.json:
        print(json.dumps(calibration.as_document()))
        return 0
    print(f"wrote {out}: task '{task.name}', {calibration.provenance['wall_seconds']:.0f} s on "
          f"{calibration.provenance['workers']} worker(s)")
    (xlo, xhi), (ylo, yhi) = calibration.spread
    print(f"  objects attempted at x {xlo:.2f} to {xhi:.2f} m, y {ylo:.2f} to {yhi:.2f} m in the robot's base frame")
    for skill in ("push", "grasp", "place"):
        if not calibration.calibrated(skill):
            continue
        table = getattr(calibration, skill)
        parts = []
        for name, cell in table.items():
            cells = cell if isinstance(cell, tuple) else (cell,)
            total = sum(c.successes for c in cells), sum(c.trials for c in cells)
            parts.append(f"{name} {total[0]}/{total[1]}")
        print(f"  {skill:<6} " + ", ".join(parts))
    for skill, row in calibration.provenance.get("held_out", {}).items():
        if isinstance(row, dict) and "physics" in row:
            physics = row["physics"]
            low, high = row["calibration_ci95"]
            print(f"  held out, {skill}: physics {physics['successes']}/{physics['trials']} ({physics['rate']:.1%}), "
                  f"the calibrated world {row['symbolic']:.1%}, the calibration's interval {low:.1%} to {high:.1%}")
    return 0


def cmd_report(args: argparse.Namespace) -> int:
    from fsa_evolve import rundir
    from fsa_evolve.executors import make_executor

    from fsa_evolve.analysis import make_report

    validate = None
    if args.drake:
        from fsa_evolve.drake.validate import validate
    with rundir.claimed(Path(args.out)), make_executor(args.workers, getattr(args, 'scheduler', None)) as executor:
        report = make_report(args.runs, args.out, trials=args.trials, seed=args.seed, executor=executor,
                             drake_trials=args.drake, validate=validate,
                             progress=lambda run: print(f"  tested {run}", file=sys.stderr))
    for name, task in report["tasks"].items():
        rates = [row["symbolic"]["success_rate"] for row in task["runs"]]
        print(f"{name}: {len(rates)} runs, {task['converged']} converged; symbolic success "
              f"{min(rates):.1%} to {max(rates):.1%} on {args.trials} scenarios each")
    print(f"wrote {args.out}/summary.md, report.json and the figures")
    return 0
