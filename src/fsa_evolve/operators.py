"""Genetic operators on genomes: named plain functions behind one contract.

``op(genome, *, rng, config, specs) -> genome`` for mutations and
``op(a, b, *, rng, config, specs) -> (child_a, child_b)`` for crossover. Each returns
new genomes that are valid (every outcome bound, every state reachable, parameters in
[0, 1]) and never modifies its inputs.
"""

from __future__ import annotations

from collections import deque
from typing import Any, Callable, Protocol

import numpy as np

from fsa_evolve.genome import Genome, Node, prune, random_params, random_target
from fsa_evolve.skills import SkillSpec


class OperatorConfig(Protocol):
    max_states: int
    sigma: float
    p_add_node: float
    p_delete_node: float
    p_mutate_node: float
    p_big_change: float
    p_new_start: float


Specs = dict[str, SkillSpec]


def _pick(items: list, rng: np.random.Generator):
    return items[int(rng.integers(len(items)))]


def _random_skill(specs: Specs, rng: np.random.Generator, *, other_than: str | None = None) -> SkillSpec:
    names = sorted(name for name in specs if name != other_than) or sorted(specs)
    return specs[_pick(names, rng)]


def _state_edges(genome: Genome) -> list[tuple[int, Node, str]]:
    edges = []
    for u in genome.states():
        targets = genome.targets(u)
        edges.extend((u, targets[k], k) for k in sorted(targets))
    return edges


def _redirect(genome: Genome, u: int, outcome: str, target: Node) -> None:
    graph = genome.graph
    old = genome.targets(u)[outcome]
    graph.remove_edge(u, old, key=outcome)
    graph.add_edge(u, target, key=outcome)


def _wire_randomly(genome: Genome, node: int, spec: SkillSpec, rng: np.random.Generator) -> None:
    graph = genome.graph
    for v, keys in list(graph._succ[node].items()):
        for k in list(keys):
            graph.remove_edge(node, v, key=k)
    for outcome in spec.outcomes:
        graph.add_edge(node, random_target(genome, rng=rng), key=outcome)


# --- in-place steps (work on a copy the caller owns) ------------------------------------------


def _add_node(genome: Genome, rng: np.random.Generator, config: OperatorConfig, specs: Specs) -> None:
    if len(genome) >= config.max_states:
        return
    graph = genome.graph
    spec = _random_skill(specs, rng)
    node = genome.new_node_id()
    graph.add_node(node, skill=spec.name, params=random_params(spec, rng=rng))
    for outcome in spec.outcomes:
        graph.add_edge(node, random_target(genome, rng=rng), key=outcome)
    edges = _state_edges(genome)
    edges = [e for e in edges if e[0] != node]
    indeg = {}
    for _, v, _ in edges:
        if v.__class__ is int:
            indeg[v] = indeg.get(v, 0) + 1
    # Prefer an edge into a state that keeps another way in, so no state is cut off.
    shared = [e for e in edges if e[1].__class__ is int and indeg[e[1]] > 1]
    u, _, outcome = _pick(shared or edges, rng)
    _redirect(genome, u, outcome, node)


def _delete_node(genome: Genome, rng: np.random.Generator, config: OperatorConfig, specs: Specs) -> None:
    states = genome.states()
    if len(states) <= 1:
        return
    victim = _pick(states, rng)
    survivors = [s for s in states if s != victim]
    graph = genome.graph
    for u, _, outcome in sorted(graph.in_edges(victim, keys=True)):
        if u != victim:
            _redirect(genome, u, outcome, _pick(survivors, rng))
    graph.remove_node(victim)
    if genome.start == victim:
        genome.start = _pick(survivors, rng)


def _redirect_edge(genome: Genome, rng: np.random.Generator, node: int | None = None) -> None:
    if node is None:
        node = _pick(genome.states(), rng)
    targets = genome.targets(node)
    outcome = _pick(sorted(targets), rng)
    _redirect(genome, node, outcome, random_target(genome, rng=rng, exclude=targets[outcome]))


def _perturb_params(genome: Genome, node: int, rng: np.random.Generator, sigma: float) -> None:
    params = genome.params(node)
    if params:
        noisy = np.clip(np.asarray(params) + rng.normal(0.0, sigma, len(params)), 0.0, 1.0)
        genome.graph.nodes[node]["params"] = tuple(float(p) for p in noisy)


def _recreate_node(genome: Genome, node: int, rng: np.random.Generator, specs: Specs) -> None:
    spec = _random_skill(specs, rng, other_than=genome.skill(node))
    genome.graph.nodes[node].update(skill=spec.name, params=random_params(spec, rng=rng))
    _wire_randomly(genome, node, spec, rng)


# --- public operators -------------------------------------------------------------------------


def mutate_add_node(genome: Genome, *, rng: np.random.Generator, config: OperatorConfig, specs: Specs) -> Genome:
    """A new state with a random skill takes over one incoming edge; its out-edges are random."""
    child = genome.copy()
    _add_node(child, rng, config, specs)
    return prune(child)


def mutate_delete_node(genome: Genome, *, rng: np.random.Generator, config: OperatorConfig, specs: Specs) -> Genome:
    """A random state goes; edges into it are re-aimed at random survivors."""
    child = genome.copy()
    _delete_node(child, rng, config, specs)
    return prune(child)


def mutate_redirect_edge(genome: Genome, *, rng: np.random.Generator, config: OperatorConfig, specs: Specs) -> Genome:
    """One outcome of one state leads somewhere else."""
    child = genome.copy()
    _redirect_edge(child, rng)
    return prune(child)


def mutate_params(genome: Genome, *, rng: np.random.Generator, config: OperatorConfig, specs: Specs) -> Genome:
    """Gaussian noise (``config.sigma``) on one state's parameters, clipped to [0, 1]."""
    child = genome.copy()
    with_params = [n for n in child.states() if child.params(n)]
    if with_params:
        _perturb_params(child, _pick(with_params, rng), rng, config.sigma)
    return child


def mutate_recreate_node(genome: Genome, *, rng: np.random.Generator, config: OperatorConfig, specs: Specs) -> Genome:
    """The 'big change': one state gets another skill, new parameters and new out-edges."""
    child = genome.copy()
    _recreate_node(child, _pick(child.states(), rng), rng, specs)
    return prune(child)


def mutate_start(genome: Genome, *, rng: np.random.Generator, config: OperatorConfig, specs: Specs) -> Genome:
    """Another state becomes the start; what it cannot reach is pruned."""
    child = genome.copy()
    child.start = _pick(child.states(), rng)
    return prune(child)


def mutate(genome: Genome, *, rng: np.random.Generator, config: OperatorConfig, specs: Specs) -> Genome:
    """The paper's mutation pipeline: add, delete, per-state changes, new start; then prune.

    The genome is copied only when a step first changes it, so a child that draws no change
    is the parent itself (genomes are never changed after an operator returns them).
    """
    child: Genome | None = None

    def writable() -> Genome:
        nonlocal child
        if child is None:
            child = genome.copy()
        return child

    if rng.random() < config.p_add_node:
        _add_node(writable(), rng, config, specs)
    if rng.random() < config.p_delete_node:
        _delete_node(writable(), rng, config, specs)
    for node in genome.states() if child is None else child.states():
        current = genome if child is None else child
        if node in current.graph and rng.random() < config.p_mutate_node:
            if rng.random() < config.p_big_change:
                _recreate_node(writable(), node, rng, specs)
            else:
                _redirect_edge(writable(), rng, node)
                _perturb_params(writable(), node, rng, config.sigma)
    if rng.random() < config.p_new_start:
        target = writable()
        target.start = _pick(target.states(), rng)
    return genome if child is None else prune(child)


def _bfs_undirected(genome: Genome, root: int, n: int) -> list[int]:
    graph = genome.graph
    seen = [root]
    queue = deque([root])
    while queue and len(seen) < n:
        node = queue.popleft()
        neighbours = sorted({v for v in (*graph._succ[node], *graph._pred[node]) if v.__class__ is int})
        for v in neighbours:
            if v not in seen:
                seen.append(v)
                queue.append(v)
                if len(seen) == n:
                    break
    return seen


def _implant(host: Genome, slots: list[int], donor: Genome, picked: list[int], rng: np.random.Generator) -> Genome:
    """Put the donor's ``picked`` states into the host's ``slots``; keep edges coming in."""
    child = host.copy()
    graph = child.graph
    to_slot = dict(zip(picked, slots))
    for slot, source in zip(slots, picked):
        graph.nodes[slot].update(skill=donor.skill(source), params=donor.params(source))
        for v, keys in list(graph._succ[slot].items()):
            for k in list(keys):
                graph.remove_edge(slot, v, key=k)
    for slot, source in zip(slots, picked):
        targets = donor.targets(source)
        for outcome in sorted(targets):
            target = targets[outcome]
            if target.__class__ is str:
                new_target: Node = target
            elif target in to_slot:
                new_target = to_slot[target]
            else:
                new_target = random_target(child, rng=rng)
            graph.add_edge(slot, new_target, key=outcome)
    return prune(child)


def crossover_subgraph(
    a: Genome, b: Genome, *, rng: np.random.Generator, config: OperatorConfig, specs: Specs
) -> tuple[Genome, Genome]:
    """Swap two BFS-grown subgraphs of equal size between the parents.

    Edges from outside into a swapped region are kept, edges inside it are copied across,
    outcomes that left the donor's region get a random target; then both are pruned.
    """
    n_max = max(1, min(len(a), len(b)) // 2)
    n = int(rng.integers(1, n_max + 1))
    region_a = _bfs_undirected(a, _pick(a.states(), rng), n)
    region_b = _bfs_undirected(b, _pick(b.states(), rng), n)
    n = min(len(region_a), len(region_b))
    region_a, region_b = region_a[:n], region_b[:n]
    return _implant(a, region_a, b, region_b, rng), _implant(b, region_b, a, region_a, rng)


# The registries the config's ``mutation``, ``crossover`` and ``selection`` name (the defaults
# first); ``register`` (``fsa_evolve.api.register_mutation`` and the like) adds one of the same
# contract.
MUTATIONS: dict[str, Callable[..., Genome]] = {
    "pipeline": mutate,
    "add_node": mutate_add_node,
    "delete_node": mutate_delete_node,
    "redirect_edge": mutate_redirect_edge,
    "params": mutate_params,
    "recreate_node": mutate_recreate_node,
    "start": mutate_start,
}

CROSSOVERS: dict[str, Callable[..., tuple[Genome, Genome]]] = {
    "subgraph": crossover_subgraph,
}


def select_tournament(fitness: np.ndarray, *, rng: np.random.Generator, size: int) -> int:
    """Index of the fittest (lowest) of ``size`` entrants drawn with replacement."""
    entrants = rng.integers(len(fitness), size=size)
    return int(entrants[np.argmin(fitness[entrants])])


def select_roulette(fitness: np.ndarray, *, rng: np.random.Generator, size: int = 0) -> int:
    """Fitness-proportionate for a minimised fitness: weight = worst - fitness (+ a floor)."""
    weights = fitness.max() - fitness
    weights = weights + (weights.max() * 1e-3 if weights.max() > 0 else 1.0)
    return int(rng.choice(len(fitness), p=weights / weights.sum()))


SELECTIONS: dict[str, Callable[..., int]] = {
    "tournament": select_tournament,
    "roulette": select_roulette,
}

REGISTRIES: dict[str, dict[str, Callable[..., Any]]] = {
    "mutation": MUTATIONS, "crossover": CROSSOVERS, "selection": SELECTIONS}
BUILT_IN = {kind: frozenset(registry) for kind, registry in REGISTRIES.items()}


def _same(a: Callable[..., Any], b: Callable[..., Any]) -> bool:
    """The same function, or the same one defined again (a module imported once more, a
    function that came by value to a worker): the same module, name and code. Two lambdas of
    one module share a name but not their code."""
    if a is b:
        return True
    name = getattr(a, "__qualname__", None)
    if name is None or (a.__module__, name) != (getattr(b, "__module__", None), getattr(b, "__qualname__", None)):
        return False
    code_a, code_b = getattr(a, "__code__", None), getattr(b, "__code__", None)
    return (code_a is not None and code_b is not None and code_a.co_code == code_b.co_code
            and code_a.co_consts == code_b.co_consts and code_a.co_names == code_b.co_names)


def register(kind: str, name: str, fn: Callable[..., Any]) -> None:
    """Make ``fn`` the ``kind`` operator (mutation, crossover or selection) called ``name``,
    the name an evolution config gives. A built-in name, or a name taken by another function,
    is refused; registering the same function again is allowed."""
    if kind not in REGISTRIES:
        raise ValueError(f"no operator kind {kind!r}; the kinds are {', '.join(REGISTRIES)}")
    if not isinstance(name, str) or not name.isidentifier():
        raise ValueError(f"a {kind} needs a name that is an identifier, not {name!r}")
    if not callable(fn):
        raise TypeError(f"the {kind} {name!r} is {fn!r}, which is not callable")
    registry = REGISTRIES[kind]
    if name in BUILT_IN[kind]:
        raise ValueError(f"{name!r} is a built-in {kind}; register yours under another name")
    if name in registry and not _same(registry[name], fn):
        raise ValueError(f"a {kind} named {name!r} is registered already ({registry[name].__qualname__})")
    registry[name] = fn


def registered(config: OperatorConfig) -> tuple[tuple[str, str, Callable[..., Any]], ...]:
    """The operators ``config`` names that were registered, not built in: (kind, name, fn)."""
    return tuple((kind, getattr(config, kind), REGISTRIES[kind][getattr(config, kind)])
                 for kind in ("mutation", "crossover")
                 if getattr(config, kind) not in BUILT_IN[kind] and getattr(config, kind) in REGISTRIES[kind])
