"""Publish an evolution's progress as fsa_evolve/EvolutionStatus on ``~status`` (latched), with
the best FSA so far as YAML, and the task's skill specs on ``~skills/<name>`` (as skill servers
put theirs on ``/skills/<name>``) so a viewer can show parameters in their units."""

from __future__ import annotations

import os
import socket
import time
import warnings
from typing import Any, Mapping

import rosgraph
import rospy

from fsa_evolve.checkpoint import RunState
from fsa_evolve.errors import FsaEvolveError
from fsa_evolve.fsa_io import dump_fsa
from fsa_evolve.genome import from_data, genome_to_fsa
from fsa_evolve.msg import EvolutionStatus
from fsa_evolve.reporters import BaseReporter
from fsa_evolve.ros.master import MasterWatch, master_pid
from fsa_evolve.ros.serve import spec_to_param
from fsa_evolve.skills import SkillSpec


def master_is_up(timeout: float = 2.0) -> bool:
    old = socket.getdefaulttimeout()
    socket.setdefaulttimeout(timeout)
    try:
        return rosgraph.Master("/fsa_evolve_probe").is_online()
    finally:
        socket.setdefaulttimeout(old)


class RosStatusReporter(BaseReporter):
    """One message per generation; needs a running master (checked first: init_node would hang)."""

    def __init__(self, *, task: str, seed: int, generations: int, population: int, specs: Mapping[str, SkillSpec] | None = None,
                 node_name: str = "evolve") -> None:
        if not master_is_up():
            uri = os.environ.get("ROS_MASTER_URI", "(ROS_MASTER_URI unset)")
            raise FsaEvolveError(f"--ros: no ROS master answers at {uri}; start roscore or drop --ros")
        rospy.init_node(node_name, anonymous=False, disable_signals=True)
        since = master_pid()
        params = {f"~skills/{name}": spec_to_param(spec, "symbolic") for name, spec in (specs or {}).items()}
        for key, value in params.items():
            rospy.set_param(key, value)
        # A restarted roscore hears of the status topic and the skills again (the viewer finds both).
        MasterWatch(since, on_restart=lambda: [rospy.set_param(key, value) for key, value in params.items()])
        # Synchronous publishing (queue_size None): a message is on its way to every subscriber
        # when publish returns, so the last one is not lost when the process ends right after.
        # One message per generation costs the run nothing; rospy warns about None regardless.
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", SyntaxWarning)
            self.publisher = rospy.Publisher("~status", EvolutionStatus, queue_size=None, latch=True)
        self.task = task
        self.seed = seed
        self.generations = generations
        self.population = population
        self._started = time.monotonic()
        self._first = (0, 0)  # (generations, evaluations) done before this process (a resumed run)
        self._last: EvolutionStatus | None = None
        self._champion: tuple[int, float] | None = None
        self._yaml = ""
        self._holdout: tuple[int, Mapping[str, Any]] | None = None  # (generation, the champion held out)

    def on_start(self, state: RunState) -> None:
        self._started = time.monotonic()
        self._first = (len(state.history), len(state.history) * self.population)
        held = [h for h in state.history if "holdout" in h]  # a resumed run's last measurement
        self._holdout = (held[-1]["generation"], held[-1]["holdout"]) if held else None

    def _held_out(self, message: EvolutionStatus) -> None:
        if self._holdout is None:
            message.holdout_generation = -1
            return
        g, held = self._holdout
        message.holdout_generation, message.holdout_trials = g, held["trials"]
        message.holdout_successes, message.holdout_success_rate = held["successes"], held["success_rate"]
        message.holdout_ci95 = list(held["success_rate_ci95"])

    def on_generation(self, stats: dict[str, Any], state: RunState) -> None:
        g, evaluations = stats["generation"], stats["evaluations"]
        elapsed = time.monotonic() - self._started
        done_gens, done_evals = g + 1 - self._first[0], evaluations - self._first[1]
        rate = done_evals / elapsed if elapsed > 0 else 0.0
        left = elapsed / done_gens * (self.generations - 1 - g) if done_gens > 0 else -1.0
        best = state.best
        if best is not None and self._champion != (best.generation, best.fitness):
            self._champion = (best.generation, best.fitness)
            self._yaml = dump_fsa(genome_to_fsa(from_data(best.genome)), task=self.task)
        self._last = EvolutionStatus(
            task=self.task, seed=self.seed, generation=g,
            generations=self.generations, evaluations=evaluations,
            best_fitness=stats["best"], mean_fitness=stats["mean"],
            best_so_far=stats["best_so_far"], best_success_rate=stats["best_success_rate"],
            best_states=stats["best_size"], elapsed=elapsed, evaluations_per_second=rate,
            seconds_left=max(left, 0.0) if left >= 0 else -1.0, champion=self._yaml,
            history_best=[h["best"] for h in state.history], history_mean=[h["mean"] for h in state.history])
        if "holdout" in stats:
            self._holdout = (g, stats["holdout"])
        self._held_out(self._last)
        self.publisher.publish(self._last)

    def on_finished(self, result: Any) -> None:
        if self._last is not None:  # the same generation, marked finished, with the confirmed champion
            self._last.finished, self._last.stop_reason, self._last.seconds_left = True, result.stop_reason, 0.0
            self._last.champion = dump_fsa(result.best, task=self.task)
            if result.holdout is not None:  # the champion returned, which may not be the best so far
                self._holdout = (self._last.generation, result.holdout)
                self._held_out(self._last)
            self.publisher.publish(self._last)
        rospy.signal_shutdown("evolution finished")
