"""The wave task with a mutation of one's own, registered where the task is made, so that
every process that imports this module to find the task has the mutation too."""

from fsa_evolve.api import register_mutation
from wave_task import make_task as wave_task


def strongest(genome, *, rng, config, specs):
    """A copy with every wave at full strength."""
    child = genome.copy()
    for node in child.states():
        if child.skill(node) == "wave":
            child.graph.nodes[node]["params"] = (1.0,)
    return child


register_mutation("strongest", strongest)


def make_task():
    return wave_task()
