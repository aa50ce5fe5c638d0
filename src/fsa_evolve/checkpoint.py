"""Checkpoints: the whole state of a run between two generations, as checksummed JSON.

Not a pickle: a checkpoint outlives the code that wrote it and can be read by anything.
It is written atomically, and refused whole (never half-loaded) when it is truncated,
edited, of another format or version, or made by a different run.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NamedTuple

from fsa_evolve.atomic import write_atomic
from fsa_evolve.config import EvolutionConfig
from fsa_evolve.errors import InputError
from fsa_evolve.genome import check_genome, from_data
from fsa_evolve.inputs import MAX_DEPTH, MAX_RUN_FILE, json_depth, read_text
from fsa_evolve.skills import SkillSpec
from fsa_evolve.streams import resumed_rng

FORMAT = "fsa_evolve.checkpoint"
VERSION = 1


class Score(NamedTuple):
    """How one individual of a generation did; stored in a checkpoint as a list of five numbers
    (four in checkpoints of older versions, whose individuals all had the config's trials)."""

    fitness: float  # mean trial fitness, without the size penalty
    successes: int  # trials that succeeded
    steps: int  # steps over all its trials
    states: int  # the genome's states (the size penalty's measure)
    trials: int  # the trials behind it: the config's, or more for an elite that keeps them (resample)


@dataclass
class Best:
    genome: dict[str, Any]  # genome data (fsa_evolve.genome.to_data)
    fitness: float
    successes: int
    generation: int


@dataclass
class RunState:
    """Everything needed to continue a run exactly, taken after generation ``generation``."""

    generation: int  # the last generation evaluated; -1 before the first
    population: list[dict[str, Any]]  # genome data
    scores: list[Score]  # per individual, in population order
    rng_state: dict[str, Any]  # of the parent-selection Generator
    best: Best | None = None
    stall: int = 0
    history: list[dict[str, Any]] = field(default_factory=list)
    finished: bool = False
    stop_reason: str | None = None
    contender: dict[str, Any] | None = None  # genome data: the best of the staged rule's tests that failed


def _digest(payload: dict[str, Any]) -> str:
    text = json.dumps(payload, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def save_checkpoint(path: str | Path, run: dict[str, Any], state: RunState) -> None:
    best = state.best
    payload = {
        "run": run,
        "generation": state.generation,
        "population": state.population,
        "scores": state.scores,
        "rng_state": state.rng_state,
        "best": None if best is None else {
            "genome": best.genome, "fitness": best.fitness,
            "successes": best.successes, "generation": best.generation,
        },
        "stall": state.stall,
        "history": state.history,
        "finished": state.finished,
        "stop_reason": state.stop_reason,
        **({} if state.contender is None else {"contender": state.contender}),
    }
    document = {"format": FORMAT, "version": VERSION, "sha256": _digest(payload), "payload": payload}
    write_atomic(path, json.dumps(document, separators=(",", ":")))


def load_checkpoint(
    path: str | Path, *, run: dict[str, Any], specs: dict[str, SkillSpec]
) -> RunState:
    """The state in ``path``, which must have been written by a run identical to ``run``."""
    source = str(path)
    text = read_text(path, what="checkpoint", limit=MAX_RUN_FILE)
    if json_depth(text) > MAX_DEPTH:
        raise InputError(source, f"not a checkpoint: JSON nested deeper than {MAX_DEPTH} levels")
    try:
        document = json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError(source, f"not a checkpoint, or a truncated one: invalid JSON at char {exc.pos}") \
            from None
    if not isinstance(document, dict) or document.get("format") != FORMAT:
        raise InputError(source, f"not an fsa_evolve checkpoint (format should be '{FORMAT}')")
    if document.get("version") != VERSION:
        raise InputError(source, f"checkpoint version {document.get('version')!r} is not supported; "
                         f"this fsa_evolve reads version {VERSION}")
    payload = document.get("payload")
    if not isinstance(payload, dict) or document.get("sha256") != _digest(payload):
        raise InputError(source, "corrupt checkpoint: its checksum does not match its content")
    theirs = payload.get("run")
    if isinstance(theirs, dict) and isinstance(theirs.get("config"), dict) and isinstance(run.get("config"), dict):
        # A setting added after the checkpoint was written: the run used its default.
        defaults = EvolutionConfig().to_dict()
        theirs = {**theirs, "config": {**{k: v for k, v in defaults.items() if k in run["config"]},
                                       **theirs["config"]}}
    if theirs != run:
        if not isinstance(theirs, dict):
            raise InputError(source, "malformed checkpoint: 'run' is not a mapping of the run's identity")
        diff = sorted(k for k in set(theirs) | set(run) if theirs.get(k) != run.get(k))
        a, b = theirs.get("config"), run.get("config")
        if "config" in diff and isinstance(a, dict) and isinstance(b, dict):
            diff = [k for k in diff if k != "config"] + sorted(
                f"config.{k}" for k in set(a) | set(b) if a.get(k) != b.get(k))
        raise InputError(source, "the checkpoint belongs to a different run (differs in "
                         f"{', '.join(diff)}); resume with the arguments it was started with")
    try:
        best_data = payload["best"]
        best = None if best_data is None else Best(
            best_data["genome"], float(best_data["fitness"]),
            int(best_data["successes"]), int(best_data["generation"]))
        state = RunState(
            generation=int(payload["generation"]), population=list(payload["population"]),
            scores=list(payload["scores"]), rng_state=payload["rng_state"], best=best,
            stall=int(payload["stall"]), history=list(payload["history"]),
            finished=bool(payload["finished"]), stop_reason=payload["stop_reason"],
            contender=payload.get("contender"),
        )
        genomes = [from_data(g) for g in state.population + ([best.genome] if best else [])
                   + ([state.contender] if state.contender is not None else [])]
    except (KeyError, TypeError, ValueError, IndexError, AttributeError, OverflowError) as exc:  # int(inf)
        raise InputError(source, f"malformed checkpoint: {type(exc).__name__} {exc}") from None
    for i, genome in enumerate(genomes):
        problems = check_genome(genome, specs)
        if problems:
            raise InputError(source, f"malformed checkpoint: genome {i}: {problems[0]}")
    if len(state.scores) != len(state.population):
        raise InputError(source, "malformed checkpoint: scores and population differ in length")
    trials = run["config"]["trials"] if isinstance(run.get("config"), dict) else None
    for i, row in enumerate(state.scores):
        if not isinstance(row, list) or len(row) not in (len(Score._fields) - 1, len(Score._fields)) \
                or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in row):
            raise InputError(source, f"malformed checkpoint: scores[{i}] is not {len(Score._fields)} numbers "
                             f"({', '.join(Score._fields)})")
    state.scores = [Score(*row) if len(row) == len(Score._fields) else Score(*row, trials) for row in state.scores]
    for i, score in enumerate(state.scores):
        if not isinstance(score.trials, int) or score.trials < 1:
            raise InputError(source, f"malformed checkpoint: scores[{i}] counts {score.trials!r} trials, "
                             "not a whole number of at least 1")
    try:
        resumed_rng(state.rng_state)
    except (TypeError, ValueError, KeyError) as exc:
        raise InputError(source, f"malformed checkpoint: rng_state is not a PCG64 state ({exc})") from None
    return state
