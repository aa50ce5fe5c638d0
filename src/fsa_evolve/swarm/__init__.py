"""The Jasmine swarm of "Stability of On-Line and On-Board Evolving of Adaptive Collective
Behavior": Moore automata, their phenome strings, on-board evolution, an arena, the serial
link to real robots.

A part of its own: it imports only the package's shared utilities (errors, atomic writes,
bounded inputs, random streams, executors, figures), never the manipulation core, and adds
its commands to ``fsa-evolve`` through ``fsa_evolve.swarm.cli.COMMANDS``. The names below are
its public API; the modules hold the rest.
"""

import importlib
from typing import Any

# Each public name and the module that defines it; a name is imported on first use (PEP 562),
# so that importing the package (as every fsa-evolve command does, for its sub-commands)
# loads neither the swarm's numba kernels nor its serial link.
_HOME = {
    "Arena": "arena", "ArenaConfig": "arena",
    "CompiledAutomaton": "automaton", "MooreAutomaton": "automaton", "compile_automaton": "automaton",
    "run_experiment": "experiment", "write_experiment": "experiment",
    "MutationConfig": "mutation", "mutate": "mutation",
    "OfflineConfig": "offline", "evolve_offline": "offline", "write_offline": "offline",
    "ShadowEvaluator": "onboard", "Swarm": "onboard", "SwarmConfig": "onboard", "SwarmRun": "onboard",
    "actions": "onboard", "after_move": "onboard", "calc_fitness_coll_avoid": "onboard",
    "collision_avoidance": "onboard", "run_swarm": "onboard",
    "PhenomeError": "phenome", "compiled_phenome": "phenome", "decode": "phenome", "encode": "phenome",
    "load_yaml": "phenome", "read_phenome": "phenome",
    "JasmineFirmware": "station", "SimulatedStation": "station",
    "RetryPolicy": "upload", "SerialHost": "upload", "UploadResult": "upload", "upload": "upload",
}

__all__ = sorted(_HOME)

# The function upload shares its name with its module, which would shadow it once imported: it
# is bound now (the module needs only the standard library and the wire format).
from fsa_evolve.swarm.upload import upload  # noqa: E402


def __getattr__(name: str) -> Any:
    if name not in _HOME:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{_HOME[name]}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *_HOME})
