"""The genome: a networkx MultiDiGraph of skill states whose edges are keyed by outcome.

States are integer nodes carrying ``skill`` and ``params``; the machine's outcomes
(``succeeded``, ``failed``) are string nodes without out-edges. Every state has exactly
one out-edge per outcome of its skill, and every state is reachable from ``start``.
"""

from __future__ import annotations

import re
from collections import deque
from typing import Any, Sequence

import networkx as nx
import numpy as np

from fsa_evolve.fsa import DEFAULT_OUTCOMES, SkillFsa, State
from fsa_evolve.skills import SkillSpec

Node = int | str


class Genome:
    """A graph plus its start state. Operators copy; nothing here mutates a caller's genome."""

    __slots__ = ("graph", "start")

    def __init__(self, graph: nx.MultiDiGraph, start: int) -> None:
        self.graph = graph
        self.start = start

    @property
    def outcomes(self) -> tuple[str, ...]:
        """The machine's outcomes (terminal nodes)."""
        return self.graph.graph["outcomes"]

    def states(self) -> list[int]:
        """State ids in ascending order: operators must never depend on graph insertion order."""
        return sorted(n for n in self.graph if n.__class__ is int)

    def __len__(self) -> int:
        return sum(1 for n in self.graph if n.__class__ is int)

    def skill(self, node: int) -> str:
        """The skill state ``node`` runs."""
        return self.graph.nodes[node]["skill"]

    def params(self, node: int) -> tuple[float, ...]:
        """State ``node``'s parameters, 0 .. 1 (set ``graph.nodes[node]["params"]`` on a copy)."""
        return self.graph.nodes[node]["params"]

    def targets(self, node: int) -> dict[str, Node]:
        """Outcome -> target of one state's out-edges."""
        return {key: v for v, keys in self.graph._succ[node].items() for key in keys}

    def copy(self) -> "Genome":
        """A genome an operator may change (the graph's structure copied)."""
        # Node attribute values are immutable (str, tuple), so sharing them is safe.
        src = self.graph
        g = nx.MultiDiGraph()
        g.graph.update(src.graph)
        g.add_nodes_from((n, dict(d)) for n, d in src._node.items())
        g.add_edges_from((u, v, k) for u, nbrs in src._succ.items() for v, ks in nbrs.items() for k in ks)
        return Genome(g, self.start)

    def new_node_id(self) -> int:
        """An id no state has yet."""
        return max(self.states(), default=-1) + 1

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Genome) and to_data(self) == to_data(other)

    def __repr__(self) -> str:
        return f"Genome(start={self.start}, states={len(self)})"


def empty_graph(outcomes: Sequence[str]) -> nx.MultiDiGraph:
    graph = nx.MultiDiGraph(outcomes=tuple(outcomes))
    graph.add_nodes_from(outcomes)
    return graph


def random_target(genome: Genome, *, rng: np.random.Generator, exclude: Node | None = None) -> Node:
    """A uniformly random machine outcome or state (in a canonical order)."""
    choices: list[Node] = [n for n in (*genome.outcomes, *genome.states()) if n != exclude]
    return choices[int(rng.integers(len(choices)))]


def random_params(spec: SkillSpec, *, rng: np.random.Generator) -> tuple[float, ...]:
    """Fresh parameters: uniform in [0, 1], or in the middle ``init`` share where a spec asks
    (network weights start small, so a new net moves gently instead of saturating)."""
    draws = rng.random(spec.n_params)
    if all(p.init == 1.0 for p in spec.params):
        return tuple(float(x) for x in draws)
    return tuple(float(0.5 + p.init * (x - 0.5)) for p, x in zip(spec.params, draws))


def random_genome(
    specs: dict[str, SkillSpec],
    *,
    rng: np.random.Generator,
    n_states: int,
    outcomes: Sequence[str] = DEFAULT_OUTCOMES,
) -> Genome:
    """``n_states`` random states with random out-edges, pruned to those reachable from state 0."""
    names = sorted(specs)
    graph = empty_graph(outcomes)
    for node in range(n_states):
        spec = specs[names[int(rng.integers(len(names)))]]
        graph.add_node(node, skill=spec.name, params=random_params(spec, rng=rng))
    genome = Genome(graph, 0)
    for node in range(n_states):
        for outcome in specs[genome.skill(node)].outcomes:
            graph.add_edge(node, random_target(genome, rng=rng), key=outcome)
    prune(genome)
    return genome


def reachable(genome: Genome) -> set[int]:
    succ = genome.graph._succ
    seen = {genome.start}
    frontier = [genome.start]
    while frontier:
        for v in succ[frontier.pop()]:
            if v.__class__ is int and v not in seen:
                seen.add(v)
                frontier.append(v)
    return seen


def prune(genome: Genome) -> Genome:
    """Remove, in place, the states that cannot be reached from the start."""
    keep = reachable(genome)
    dead = [n for n in genome.graph if n.__class__ is int and n not in keep]
    genome.graph.remove_nodes_from(dead)
    return genome


def state_stem(skill: str) -> str:
    """The stem of a state's name: the skill, or ``fsa_reach`` for ``fsa:reach.yaml``, so that
    names stay valid ROS parameter names (letters, digits, underscores)."""
    if skill.startswith("fsa:"):
        skill = "fsa_" + skill[4:].rsplit("/", 1)[-1].removesuffix(".yaml")
    return re.sub(r"[^A-Za-z0-9_]", "_", skill)


def genome_to_fsa(genome: Genome) -> SkillFsa:
    """Name states ``<skill>_<k>`` in breadth-first order from the start: stable and readable."""
    order: list[int] = []
    seen = {genome.start}
    queue = deque([genome.start])
    while queue:
        node = queue.popleft()
        order.append(node)
        targets = genome.targets(node)
        for outcome in sorted(targets):
            v = targets[outcome]
            if v.__class__ is int and v not in seen:
                seen.add(v)
                queue.append(v)
    counts: dict[str, int] = {}
    names: dict[int, str] = {}
    for node in order:
        stem = state_stem(genome.skill(node))
        counts[stem] = counts.get(stem, 0) + 1
        names[node] = f"{stem}_{counts[stem]}"
    states = []
    for node in order:
        targets = genome.targets(node)
        transitions = tuple(
            (outcome, names[v] if v.__class__ is int else v) for outcome, v in sorted(targets.items())
        )
        states.append(State(names[node], genome.skill(node), genome.params(node), transitions))
    return SkillFsa(names[genome.start], tuple(states), genome.outcomes)


def fsa_to_genome(fsa: SkillFsa) -> Genome:
    ids = {state.name: i for i, state in enumerate(fsa.states)}
    graph = empty_graph(fsa.outcomes)
    for state in fsa.states:
        graph.add_node(ids[state.name], skill=state.skill, params=tuple(float(p) for p in state.params))
    for state in fsa.states:
        for outcome, target in state.transitions:
            graph.add_edge(ids[state.name], ids.get(target, target), key=outcome)
    return Genome(graph, ids[fsa.start])


def check_genome(genome: Genome, specs: dict[str, SkillSpec]) -> list[str]:
    """Every broken invariant, as readable sentences; an empty list means the genome is valid."""
    problems: list[str] = []
    graph = genome.graph
    states = genome.states()
    if not states:
        problems.append("no states")
    if genome.start not in graph or genome.start.__class__ is not int:
        problems.append(f"start {genome.start!r} is not a state")
        return problems
    for outcome in genome.outcomes:
        if outcome not in graph:
            problems.append(f"machine outcome {outcome!r} is missing")
        elif graph.out_degree(outcome):
            problems.append(f"machine outcome {outcome!r} has out-edges")
    for node in graph:
        if node.__class__ is not int and node not in genome.outcomes:
            problems.append(f"node {node!r} is neither a state nor a machine outcome")
    for node in states:
        data = graph.nodes[node]
        spec = specs.get(data.get("skill"))
        if spec is None:
            problems.append(f"state {node} has unknown skill {data.get('skill')!r}")
            continue
        params = data.get("params")
        if not isinstance(params, tuple) or len(params) != spec.n_params:
            problems.append(f"state {node} has params {params!r}, wants {spec.n_params}")
        elif not all(isinstance(p, float) and 0.0 <= p <= 1.0 for p in params):
            problems.append(f"state {node} has a parameter outside [0, 1]: {params}")
        keys = sorted(k for _, _, k in graph.out_edges(node, keys=True))
        if keys != sorted(spec.outcomes):
            problems.append(f"state {node} ({spec.name}) binds {keys}, wants {sorted(spec.outcomes)}")
    unreachable = set(states) - reachable(genome)
    if unreachable:
        problems.append(f"states {sorted(unreachable)} are unreachable from {genome.start}")
    return problems


def to_data(genome: Genome) -> dict[str, Any]:
    """A JSON-able form that round-trips exactly (checkpoints, worker messages)."""
    return {
        "start": genome.start,
        "outcomes": list(genome.outcomes),
        "states": [
            [node, genome.skill(node), list(genome.params(node)), sorted(genome.targets(node).items())]
            for node in sorted(genome.states())
        ],
    }


def from_data(data: dict[str, Any]) -> Genome:
    graph = empty_graph(tuple(data["outcomes"]))
    for node, skill, params, _ in data["states"]:
        graph.add_node(int(node), skill=str(skill), params=tuple(float(p) for p in params))
    for node, _, _, transitions in data["states"]:
        for outcome, target in transitions:
            graph.add_edge(int(node), target, key=str(outcome))
    return Genome(graph, int(data["start"]))

