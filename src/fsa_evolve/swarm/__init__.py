"""The Jasmine swarm of "Stability of On-Line and On-Board Evolving of Adaptive Collective
Behavior": Moore automata, their phenome strings, on-board evolution, an arena, the serial
link to real robots.

A part of its own: it imports only the package's shared utilities (errors, atomic writes,
bounded inputs, random streams, executors, figures), never the manipulation core, and adds
its commands to ``fsa-evolve`` through ``fsa_evolve.swarm.cli.COMMANDS``. The names below are
its public API; the modules hold the rest.
"""

from fsa_evolve.swarm.arena import Arena, ArenaConfig
from fsa_evolve.swarm.automaton import CompiledAutomaton, MooreAutomaton, compile_automaton
from fsa_evolve.swarm.experiment import run_experiment, write_experiment
from fsa_evolve.swarm.mutation import MutationConfig, mutate
from fsa_evolve.swarm.offline import OfflineConfig, evolve_offline, write_offline
from fsa_evolve.swarm.onboard import ShadowEvaluator, Swarm, SwarmConfig, SwarmRun, actions, after_move, \
    calc_fitness_coll_avoid, collision_avoidance, run_swarm
from fsa_evolve.swarm.phenome import PhenomeError, compiled_phenome, decode, encode, load_yaml, read_phenome
from fsa_evolve.swarm.station import JasmineFirmware, SimulatedStation
from fsa_evolve.swarm.upload import RetryPolicy, SerialHost, UploadResult, upload

__all__ = [
    "Arena", "ArenaConfig", "CompiledAutomaton", "JasmineFirmware", "MooreAutomaton", "MutationConfig",
    "OfflineConfig", "PhenomeError", "RetryPolicy", "SerialHost", "ShadowEvaluator", "SimulatedStation", "Swarm",
    "SwarmConfig", "SwarmRun", "UploadResult", "actions", "after_move", "calc_fitness_coll_avoid",
    "collision_avoidance", "compile_automaton", "compiled_phenome", "decode", "encode", "evolve_offline",
    "load_yaml", "read_phenome", "run_experiment", "run_swarm", "upload", "write_experiment", "write_offline",
]
