"""Publish an evolution's progress as fsa_evolve/EvolutionStatus on ``~status`` (latched)."""

from __future__ import annotations

import os
import socket
from typing import Any

import rosgraph
import rospy

from fsa_evolve.checkpoint import RunState
from fsa_evolve.errors import FsaEvolveError
from fsa_evolve.msg import EvolutionStatus
from fsa_evolve.reporters import BaseReporter


def master_is_up(timeout: float = 2.0) -> bool:
    old = socket.getdefaulttimeout()
    socket.setdefaulttimeout(timeout)
    try:
        return rosgraph.Master("/fsa_evolve_probe").is_online()
    finally:
        socket.setdefaulttimeout(old)


class RosStatusReporter(BaseReporter):
    """One message per generation; needs a running master (checked first: init_node would hang)."""

    def __init__(self, *, task: str, seed: int, generations: int, node_name: str = "evolve") -> None:
        if not master_is_up():
            uri = os.environ.get("ROS_MASTER_URI", "(ROS_MASTER_URI unset)")
            raise FsaEvolveError(f"--ros: no ROS master answers at {uri}; start roscore or drop --ros")
        rospy.init_node(node_name, anonymous=False, disable_signals=True)
        self.publisher = rospy.Publisher("~status", EvolutionStatus, queue_size=10, latch=True)
        self.task = task
        self.seed = seed
        self.generations = generations

    def on_generation(self, stats: dict[str, Any], state: RunState) -> None:
        self.publisher.publish(EvolutionStatus(
            task=self.task, seed=self.seed, generation=stats["generation"],
            generations=self.generations, evaluations=stats["evaluations"],
            best_fitness=stats["best"], mean_fitness=stats["mean"],
            best_so_far=stats["best_so_far"], best_success_rate=stats["best_success_rate"],
            best_states=stats["best_size"],
        ))

    def on_finished(self, result: Any) -> None:
        rospy.signal_shutdown("evolution finished")
