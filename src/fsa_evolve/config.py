"""The evolution config: one frozen dataclass, loaded from YAML with every key checked.

Precedence: these defaults < the task's defaults < a ``--config`` file < command-line flags.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any, Mapping

from fsa_evolve.errors import InputError
from fsa_evolve.inputs import read_yaml


@dataclass(frozen=True)
class EvolutionConfig:
    population: int = 100
    generations: int = 200
    elitism: int = 2
    selection: str = "tournament"  # or "roulette"
    tournament_size: int = 3
    trials: int = 10  # episodes per evaluation, each on a fresh scenario
    budget: int = 30  # steps per episode before the machine ends with 'timeout'
    initial_states: int = 12  # random states per initial genome, before pruning
    max_states: int = 40
    p_crossover: float = 0.2
    p_add_node: float = 0.2
    p_delete_node: float = 0.1
    p_mutate_node: float = 0.1
    p_big_change: float = 0.25
    p_new_start: float = 0.05
    sigma: float = 0.05
    size_penalty: float = 0.002  # added to fitness per state: prefer small FSAs among equals
    target_fitness: float | None = None  # stop when the generation's best reaches it
    stall_generations: int | None = None  # stop after this many generations without improvement

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)


_INTS = {"population", "generations", "elitism", "tournament_size", "trials", "budget",
         "initial_states", "max_states"}
_PROBS = {"p_crossover", "p_add_node", "p_delete_node", "p_mutate_node", "p_big_change",
          "p_new_start"}
_OPTIONAL = {"target_fitness", "stall_generations"}
_MINIMA = {"population": 2, "generations": 1, "elitism": 0, "tournament_size": 1, "trials": 1,
           "budget": 1, "initial_states": 1, "max_states": 1, "stall_generations": 1}
_SELECTIONS = ("tournament", "roulette")


def _check(source: str, key: str, value: Any) -> Any:
    if key in _OPTIONAL and value is None:
        return None
    if key in _INTS or key == "stall_generations":
        if isinstance(value, bool) or not isinstance(value, int):
            raise InputError(source, f"{value!r} is not a whole number", key)
        if value < _MINIMA[key]:
            raise InputError(source, f"{value} is below the minimum {_MINIMA[key]}", key)
        return value
    if key == "selection":
        if value not in _SELECTIONS:
            raise InputError(source, f"{value!r} is not one of {', '.join(_SELECTIONS)}", key)
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise InputError(source, f"{value!r} is not a finite number", key)
    value = float(value)
    if key in _PROBS and not 0.0 <= value <= 1.0:
        raise InputError(source, f"{value} is not a probability in [0, 1]", key)
    if key in ("sigma", "size_penalty") and value < 0:
        raise InputError(source, f"{value} is negative", key)
    return value


def make_config(
    overrides: Mapping[str, Any], *, source: str, base: EvolutionConfig | None = None
) -> EvolutionConfig:
    """``base`` with ``overrides`` applied, every key and value checked."""
    known = {f.name for f in fields(EvolutionConfig)}
    values = {}
    for key, value in overrides.items():
        if key not in known:
            raise InputError(source, f"unknown key '{key}'; keys: {', '.join(sorted(known))}", str(key))
        values[key] = _check(source, key, value)
    config = dataclasses.replace(base or EvolutionConfig(), **values)
    if config.elitism >= config.population:
        raise InputError(source, f"elitism {config.elitism} must be below population {config.population}",
                         "elitism")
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
