"""The swarm commands of ``fsa-evolve``: ``swarm`` (on-line, on-board evolution runs),
``swarm-offline`` (the generational GA on the same simulator) and ``phenome``
(decode, encode, run)."""

from __future__ import annotations

import argparse
import csv
import json
import sys
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Callable, Iterator

from fsa_evolve.atomic import write_atomic
from fsa_evolve.errors import InputError
from fsa_evolve.inputs import read_text, text_lines
from fsa_evolve.paths import config_dir
from fsa_evolve.swarm.automaton import REDUCTIONS, compile_automaton

if TYPE_CHECKING:
    from fsa_evolve.swarm.onboard import SwarmConfig

SWARM_CONFIG = config_dir("swarm")  # in the checkout or the install space
DEFAULT_START = SWARM_CONFIG / "collision_avoidance.yaml"


def add_parsers(sub: argparse._SubParsersAction, positive: Callable, seed: Callable,
                add_workers: Callable[..., None]) -> None:
    p = sub.add_parser("swarm", help="on-line, on-board evolution of Moore automata in a simulated Jasmine swarm")
    p.add_argument("--robots", type=_robots, default=20, help="robots; default 20 (the arena grows beyond 20)")
    p.add_argument("--minutes", type=_minutes, default=25.0, help="length of each run; default 25")
    p.add_argument("--runs", type=positive, default=6, help="independent runs; default 6")
    p.add_argument("--seed", type=seed, default=1, help="seed of run 0..runs-1; default 1")
    p.add_argument("--reduction", choices=REDUCTIONS, default="none",
                   help="search-space reduction: none (the paper's runs) or plausibility (its proposal)")
    p.add_argument("--halving", choices=("intent", "literal"), default="intent",
                   help="fitness halving once each 30 s (intent) or as the C code does it (literal)")
    p.add_argument("--start", metavar="PHENOME", help="automaton every robot starts with (.bin or .yaml); "
                   "default config/swarm/collision_avoidance.yaml")
    p.add_argument("--hooks", type=_rate, default=0.0, metavar="P",
                   help="hardware anomaly: touching robots hook with probability P per tick (docking "
                   "connectors; about 1 %% of them come apart each tick); default 0, off")
    p.add_argument("--dead-sensors", type=_rate, default=0.0, metavar="Q",
                   help="hardware anomaly: each IR sensor of each robot reads 0 forever with probability Q; default 0")
    add_workers(p, "processes")
    p.add_argument("--out", help="folder for swarm.json, series.npz and the PNG figures")
    p.add_argument("--animate", action="store_true", help="also write DIR/run0.gif, an animation of run 0 "
                   "(links drawn while a phenome is sent, robots touching something ringed in red)")
    p.add_argument("--colour-by", choices=("fitness", "automaton"),
                   help="with --animate: colour robots by fitness (default) or by the automaton they run")
    p.add_argument("--speed", type=_speed,
                   help="with --animate: simulated seconds per second of animation; default 60")
    p.add_argument("--json", action="store_true", help="print one JSON object")

    p = sub.add_parser("swarm-offline", help="evolve a swarm automaton offline with a generational GA")
    p.add_argument("--population", type=positive, default=20, help="automata per generation; default 20")
    p.add_argument("--generations", type=positive, default=20, help="generations; default 20")
    p.add_argument("--minutes", type=_minutes, default=3.0, help="simulated minutes per evaluation; default 3")
    p.add_argument("--robots", type=_robots, default=20, help="robots per evaluation; default 20")
    p.add_argument("--seed", type=seed, default=1, help="the one seed of the run; default 1")
    p.add_argument("--start", metavar="PHENOME", help="automaton the first generation is mutated from")
    add_workers(p, "processes")
    p.add_argument("--out", required=True, help="folder for best.bin, best.yaml, history.json, fitness.png")
    p.add_argument("--json", action="store_true", help="print one JSON object")

    p = sub.add_parser("phenome", help="decode, encode or run a phenome string")
    verbs = p.add_subparsers(dest="verb", required=True, metavar="VERB")
    q = verbs.add_parser("decode", help="print a phenome (.bin) readably")
    q.add_argument("file")
    q.add_argument("--hex", action="store_true", help="FILE holds hexadecimal text, not raw bytes")
    q = verbs.add_parser("encode", help="write the phenome of a YAML automaton")
    q.add_argument("file", help="automaton (YAML, format fsa_evolve/moore)")
    q.add_argument("-o", "--output", required=True, help="phenome file to write (raw bytes)")
    q = verbs.add_parser("run", help="run a phenome on rows of sensor bytes")
    q.add_argument("file", help="phenome (.bin, or .yaml)")
    q.add_argument("--sensors", required=True, help="CSV: one row of n comma-separated bytes per tick")
    q.add_argument("--hex", action="store_true", help="FILE holds hexadecimal text")


MAX_ROBOTS = 5000  # the arena grows with the swarm; more robots than this is refused before any work


def _robots(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number of robots") from None
    if not 1 <= value <= MAX_ROBOTS:
        raise argparse.ArgumentTypeError(f"{value} robots; 1 to {MAX_ROBOTS}")
    return value


def _real(what: str, low: float, high: float, *, open_low: bool = False, unit: str = "") -> Callable[[str], float]:
    """An argparse type: a number in [low, high] (or (low, high] with ``open_low``)."""
    interval = f"{'(' if open_low else '['}{low:g}, {high:g}]{(' ' + unit) if unit else ''}"

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not {what}") from None
        if not (low < value if open_low else low <= value) or not value <= high:
            raise argparse.ArgumentTypeError(f"{value} is not in {interval}")
        return value

    return parse


_minutes = _real("a number of minutes", 0, 24 * 60, open_low=True, unit="minutes")
_speed = _real("a speed-up", 1, 36000, unit="(simulated seconds per second)")
_rate = _real("a probability", 0, 1)


MAX_HEX = 16 << 10  # a hex phenome file: 512 bytes as hex, with room for spaces and newlines


def _read(path: str, hex_text: bool = False):
    from fsa_evolve.swarm.phenome import decode, parse_hex, read_phenome

    if hex_text:
        return decode(parse_hex(read_text(path, what="hex phenome", limit=MAX_HEX), path), source=path)
    return read_phenome(path)


def _start(path: str | None) -> bytes:
    from fsa_evolve.swarm.phenome import encode, read_phenome

    return encode(read_phenome(str(path or DEFAULT_START)))


# --- phenome ------------------------------------------------------------------------------------


def cmd_phenome(args: argparse.Namespace) -> int:
    from fsa_evolve.swarm.phenome import encode, read_phenome

    if args.verb == "decode":
        a = _read(args.file, args.hex)
        data = encode(a)
        print(f"{args.file}: {len(data)} bytes, {len(a.states)} states, sensors h1..h{a.n_sensors}")
        print(a.describe())
        return 0
    if args.verb == "encode":
        a = read_phenome(args.file)
        data = encode(a)
        write_atomic(args.output, data)
        print(f"wrote {args.output}: {len(data)} bytes, {len(a.states)} states")
        return 0
    a = _read(args.file, args.hex)
    rows = _sensor_rows(args.sensors, a.n_sensors)
    c = compile_automaton(a)
    q = 0
    for h in rows:  # printed as read: a long recording is never held whole
        s = a.states[q]
        sys.stdout.write(f"{s.id} {s.instruction} {s.param}\n")
        q = c.step[q](h)
    return 0


def _sensor_rows(path: str, n: int) -> Iterator[list[int]]:
    """The rows of a sensor CSV file, streamed (a recording may be long); lines are bounded."""
    for line_no, line in text_lines(path, what="sensor file"):
        row = next(csv.reader([line]), [])
        if not row or all(not cell.strip() for cell in row) or row[0].lstrip().startswith("#"):
            continue
        if len(row) != n:
            raise InputError(path, f"{len(row)} values; each row needs {n} sensor bytes (h1..h{n})", f"line {line_no}")
        values = []
        for k, cell in enumerate(row, 1):
            try:
                v = int(cell.strip())
            except ValueError:
                raise InputError(path, f"h{k} = {cell.strip()!r} is not a whole number 0..255",
                                 f"line {line_no}") from None
            if not 0 <= v <= 255:
                raise InputError(path, f"h{k} = {v} is not a byte 0..255", f"line {line_no}")
            values.append(v)
        yield values


# --- swarm --------------------------------------------------------------------------------------


def _swarm_config(args: argparse.Namespace) -> SwarmConfig:
    from fsa_evolve.swarm.onboard import SwarmConfig

    base = SwarmConfig()
    arena = base.arena.scaled(args.robots) if args.robots > base.robots else base.arena
    arena = replace(arena, hook_rate=getattr(args, "hooks", 0.0), dead_sensors=getattr(args, "dead_sensors", 0.0))
    return SwarmConfig(robots=args.robots, minutes=args.minutes, arena=arena,
                       reduction=getattr(args, "reduction", "none"), halving=getattr(args, "halving", "intent"))


def cmd_swarm(args: argparse.Namespace) -> int:
    from fsa_evolve.progress import progress_bar

    from fsa_evolve.executors import make_executor
    from fsa_evolve.swarm.experiment import run_experiment, write_experiment

    for flag, value in (("--colour-by", args.colour_by), ("--speed", args.speed)):
        if value is not None and not args.animate:
            raise InputError(flag, "only with --animate")
    if args.animate and not args.out:
        raise InputError("--animate", "the animation is written into the run's folder: give --out DIR")
    start = _start(args.start)
    config = _swarm_config(args)
    out = Path(args.out) if args.out else None
    with make_executor(args.workers, args.scheduler) as executor, \
            progress_bar("swarm", "run", total=args.runs) as bar:
        exp = run_experiment(start, config, seed=args.seed, runs=args.runs, executor=executor,
                             progress=lambda done, total: bar.update(done - bar.n))
    summary = exp.summary()
    if out is not None:
        write_experiment(exp, out, start)
        if args.animate:
            from fsa_evolve.swarm.plots import animate_run

            animate_run(exp.first, out / "run0.gif", colour=args.colour_by or "fitness", speed=args.speed or 60.0)
    if args.json:
        print(json.dumps(summary))
        return 0
    print(f"{summary['runs']} run(s) x {config.minutes:g} min x {config.robots} robots, reduction "
          f"{config.reduction}, seed {args.seed} ({summary['seconds_per_run']:.2f} s per run):")
    for key, label in (("clustered", "clustered at the end"),
                       ("unclustered_positive_fitness", "unclustered with positive fitness"),
                       ("collision_avoidance", "unclustered showing collision avoidance"),
                       ("positive_fitness_all", "all robots with positive fitness")):
        low, high = summary[f"{key}_ci95"]
        print(f"  {label:<42} {summary[key]:6.1%}  (95 % CI {low:.1%} to {high:.1%})")
    print(f"  mean fitness: all {summary['mean_fitness']:.0f}, unclustered {summary['mean_fitness_unclustered']:.0f}; "
          f"distinct automata per run {summary['distinct_phenomes']:.1f}, peak RAM {summary['peak_ram']:.0f} B")
    if out is not None:
        print(f"  files: {out}/swarm.json, series.npz, fitness.png, arena-*.png, final/"
              + (", run0.gif" if args.animate else ""))
    return 0


def cmd_swarm_offline(args: argparse.Namespace) -> int:
    from fsa_evolve.progress import progress_bar

    from fsa_evolve.executors import make_executor
    from fsa_evolve.swarm.offline import OfflineConfig, evolve_offline, write_offline

    start = _start(args.start)
    swarm = _swarm_config(args)
    config = OfflineConfig(population=args.population, generations=args.generations)
    with make_executor(args.workers, args.scheduler) as executor, \
            progress_bar("swarm-offline", "gen", total=args.generations) as bar:
        result = evolve_offline(start, config, swarm, seed=args.seed, executor=executor,
                                progress=lambda g: bar.update(g - bar.n))
    files = write_offline(result, Path(args.out))
    if args.json:
        print(json.dumps({k: v for k, v in result.summary().items()}))
        return 0
    s = result.summary()
    print(f"offline GA: {args.generations} generations x {args.population} automata, {swarm.minutes:g} simulated "
          f"min each: best fitness {s['best_fitness']:.1f} (start {s['start_fitness']:.1f}), "
          f"{s['best_bytes']} bytes; {s['seconds']:.0f} s")
    print(f"  files: {files['best']}, {files['yaml']}, {files['fitness']}")
    return 0


# The commands this part adds to ``fsa-evolve`` (``add_parsers`` declares their arguments).
COMMANDS: dict[str, Callable[[argparse.Namespace], int]] = {
    "swarm": cmd_swarm, "swarm-offline": cmd_swarm_offline, "phenome": cmd_phenome}
