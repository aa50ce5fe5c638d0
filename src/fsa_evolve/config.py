"""The evolution config: one frozen dataclass, loaded from YAML with every key checked.

Precedence: these defaults < the task's defaults < a ``--config`` file < command-line flags.
The defaults here are the ones every task shares; a task's ``defaults`` hold only what
differs for it (``config/<task>.yaml`` writes both out, generated from them).
Each field's check (its kind and bounds) sits beside it; the GA's operators are chosen by name
from the registries in ``fsa_evolve.operators``, so a new one needs no change to the engine.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any, Mapping

from fsa_evolve.errors import InputError
from fsa_evolve.inputs import read_yaml


def _setting(default: Any, kind: str, *, minimum: int | None = None, maximum: int | None = None, choices: str = "",
             optional: bool = False, doc: str) -> Any:
    """A field with its check beside it: ``kind`` is int, bool, prob (a probability), nonneg (a
    number >= 0), number or choice (a name in the registry ``choices`` of fsa_evolve.operators);
    a value may be None (off) when its default is, or when ``optional``. ``maximum`` caps a size
    that takes memory or time in proportion, so that a typo is refused before the work starts;
    ``doc`` says what it does, for the configuration reference."""
    return field(default=default, metadata={"kind": kind, "minimum": minimum, "maximum": maximum, "choices": choices,
                                            "optional": optional or default is None, "doc": doc})


@dataclass(frozen=True)
class EvolutionConfig:
    """The settings of an evolution (``docs/config.md`` lists them, made from the fields below)."""

    population: int = _setting(100, "int", minimum=2, maximum=100_000, doc="genomes per generation")
    generations: int = _setting(300, "int", minimum=1, maximum=1_000_000, doc="generations at most")
    elitism: int = _setting(2, "int", minimum=0, doc="the best genomes carried over unchanged each generation")
    selection: str = _setting("tournament", "choice", choices="SELECTIONS",
                              doc="how parents are chosen: tournament, roulette, or one registered")
    tournament_size: int = _setting(3, "int", minimum=1, doc="entrants of a tournament, drawn with replacement")
    trials: int = _setting(10, "int", minimum=1, maximum=100_000,
                           doc="episodes per evaluation, each on a fresh scenario")
    budget: int = _setting(30, "int", minimum=1, maximum=100_000,
                           doc="steps per episode before the machine ends with 'timeout'")
    initial_states: int = _setting(12, "int", minimum=1, maximum=1_000,
                                   doc="random states per initial genome, before pruning")
    max_states: int = _setting(40, "int", minimum=1, maximum=1_000, doc="states a mutation may grow a genome to")
    mutation: str = _setting("pipeline", "choice", choices="MUTATIONS",
                             doc="the operator a child gets: pipeline (each mutation with its probability "
                                 "below), one of the single mutations, or one registered")
    crossover: str = _setting("subgraph", "choice", choices="CROSSOVERS",
                              doc="the operator of two parents, with p_crossover, before mutation")
    p_crossover: float = _setting(0.2, "prob", doc="chance a child has two parents")
    p_add_node: float = _setting(0.2, "prob", doc="pipeline: chance of a new state")
    p_delete_node: float = _setting(0.1, "prob", doc="pipeline: chance a state is removed")
    p_mutate_node: float = _setting(0.1, "prob", doc="pipeline: chance per state of a change (one "
                                                                 "edge redirected and its parameters perturbed)")
    p_big_change: float = _setting(0.25, "prob",
                                   doc="pipeline: of those changes, the share that draws the state anew, "
                                       "skill and parameters (the \"big change\")")
    p_new_start: float = _setting(0.05, "prob", doc="pipeline: chance the start moves to another state")
    sigma: float = _setting(0.05, "nonneg", doc="the Gaussian step of a parameter (parameters run 0 to 1)")
    size_penalty: float = _setting(0.002, "nonneg",
                                   doc="added to fitness per state: prefer small FSAs among equals")
    target_fitness: float | None = _setting(None, "number",
                                            doc="stop when the generation's best reaches it (and, with "
                                                "target_success, passes the stop test)")
    stall_generations: int | None = _setting(None, "int", minimum=1,
                                             doc="stop after this many generations without improvement")
    target_success: float | None = _setting(None, "prob",
                                            doc="the staged stop rule (fsa_evolve.stopping): a generation's "
                                                "best that reaches target_fitness is re-tested on up to 3,000 "
                                                "fresh scenarios and passes only when an exact binomial test puts "
                                                "it above target_success - target_margin (5 % error over the run)")
    target_margin: float = _setting(0.0, "prob", doc="the stop test's margin: it passes an FSA only when sure it "
                                                      "succeeds more often than target_success - target_margin")
    resample: bool = _setting(False, "bool",
                              doc="elites keep the trials of every generation they lived through; genomes are "
                                  "ranked by their mean over all their trials, shrunk towards the population's "
                                  "mean by one evaluation's worth, and the best so far is the one that leads now")
    holdout_every: int | None = _setting(10, "int", minimum=1, optional=True,
                                         doc="re-test the best so far on the fixed held-out scenarios every so "
                                             "many generations (and at the end); none: only at the end")
    holdout_trials: int = _setting(100, "int", minimum=1, maximum=100_000, doc="held-out scenarios")
    islands: int = _setting(1, "int", minimum=1, maximum=1_000,
                            doc="populations that evolve apart, the best of each moving to the next island "
                                "every migration_every generations")
    migration_every: int = _setting(10, "int", minimum=1, doc="generations between migrations")
    restart_after: int | None = _setting(None, "int", minimum=1,
                                         doc="stalled generations before the population restarts from the best "
                                             "so far: half its mutants, half new random genomes")

    def to_dict(self) -> dict[str, Any]:
        """Every setting by its key, as run.json and checkpoints record them."""
        return dataclasses.asdict(self)


FIELDS = {f.name: f for f in fields(EvolutionConfig)}


def _check(source: str, key: str, value: Any) -> Any:
    meta = FIELDS[key].metadata
    kind = meta["kind"]
    if value is None and meta["optional"]:
        return None
    if kind == "int":
        if isinstance(value, bool) or not isinstance(value, int):
            raise InputError(source, f"{value!r} is not a whole number", key)
        if value < meta["minimum"]:
            raise InputError(source, f"{value} is below the minimum {meta['minimum']}", key)
        if meta["maximum"] is not None and value > meta["maximum"]:
            raise InputError(source, f"{value:,} is above the cap of {meta['maximum']:,}", key)
        return value
    if kind == "bool":
        if not isinstance(value, bool):
            raise InputError(source, f"{value!r} is not true or false", key)
        return value
    if kind == "choice":
        from fsa_evolve import operators

        registry = getattr(operators, meta["choices"])
        if not isinstance(value, str) or value not in registry:
            raise InputError(source, f"{value!r} is not one of {', '.join(registry)}", key)
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise InputError(source, f"{value!r} is not a finite number", key)
    value = float(value)
    if kind == "prob" and not 0.0 <= value <= 1.0:
        raise InputError(source, f"{value} is not a probability in [0, 1]", key)
    if kind == "nonneg" and value < 0:
        raise InputError(source, f"{value} is negative", key)
    return value


def make_config(
    overrides: Mapping[str, Any], *, source: str, base: EvolutionConfig | None = None
) -> EvolutionConfig:
    """``base`` with ``overrides`` applied, every key and value checked."""
    values = {}
    for key, value in overrides.items():
        if key not in FIELDS:
            raise InputError(source, f"unknown key '{key}'; keys: {', '.join(sorted(FIELDS))}", str(key))
        values[key] = _check(source, key, value)
    config = dataclasses.replace(base or EvolutionConfig(), **values)
    if config.elitism >= config.population:
        raise InputError(source, f"elitism {config.elitism} must be below population {config.population}",
                         "elitism")
    if config.islands > 1 and config.population < config.islands * (config.elitism + 2):
        raise InputError(source, f"{config.islands} islands of a population of {config.population} leave fewer "
                         f"than elitism + 2 ({config.elitism + 2}) genomes to an island", "islands")
    if config.islands > 1 and config.restart_after is not None:
        raise InputError(source, "islands and restart_after are two ways out of a stall: choose one", "restart_after")
    if config.initial_states > config.max_states:
        raise InputError(source, f"initial_states {config.initial_states} exceeds max_states "
                         f"{config.max_states}", "initial_states")
    return config


def load_config_file(path: str | Path, *, base: EvolutionConfig | None = None) -> EvolutionConfig:
    source = str(path)
    data = read_yaml(path, what="config file")
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise InputError(source, "a config is a mapping of keys to values")
    return make_config(data, source=source, base=base)
