"""Invariants of genomes and genetic operators, over many random genomes and seeds."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fsa_evolve.config import EvolutionConfig
from fsa_evolve.fsa import validate_fsa
from fsa_evolve.genome import (Genome, check_genome, from_data, fsa_to_genome, genome_to_fsa,
                               random_genome, to_data)
from fsa_evolve.operators import (CROSSOVERS, MUTATIONS, crossover_subgraph, select_roulette,
                                  select_tournament)
from fsa_evolve.tasks import get_task

SPECS = get_task("grasp").library.specs
CONFIG = EvolutionConfig(max_states=12, p_add_node=0.5, p_delete_node=0.5, p_mutate_node=0.5,
                         p_new_start=0.5)

seeds = st.integers(min_value=0, max_value=2**32 - 1)
sizes = st.integers(min_value=1, max_value=12)


def make(seed: int, n: int) -> Genome:
    return random_genome(SPECS, rng=np.random.default_rng(seed), n_states=n)


def assert_valid(genome: Genome) -> None:
    assert check_genome(genome, SPECS) == []
    validate_fsa(genome_to_fsa(genome), SPECS)


@given(seed=seeds, n=sizes)
def test_random_genomes_are_valid(seed: int, n: int) -> None:
    genome = make(seed, n)
    assert_valid(genome)
    assert 1 <= len(genome) <= n


@pytest.mark.parametrize("name", sorted(MUTATIONS))
@given(seed=seeds, n=sizes, op_seed=seeds)
@settings(max_examples=60)
def test_mutation_returns_a_valid_genome_and_leaves_its_input_alone(name, seed, n, op_seed) -> None:
    genome = make(seed, n)
    before = to_data(genome)
    child = MUTATIONS[name](genome, rng=np.random.default_rng(op_seed), config=CONFIG, specs=SPECS)
    assert to_data(genome) == before
    if child is genome:  # only the lazy pipeline may hand back an unchanged parent
        assert name == "pipeline"
    else:
        assert child.graph is not genome.graph
    assert_valid(child)
    assert len(child) <= CONFIG.max_states


@pytest.mark.parametrize("name", sorted(CROSSOVERS))
@given(seed_a=seeds, seed_b=seeds, n_a=sizes, n_b=sizes, op_seed=seeds)
@settings(max_examples=80)
def test_crossover_keeps_every_node_reachable_and_parents_intact(name, seed_a, seed_b, n_a, n_b,
                                                                 op_seed) -> None:
    a, b = make(seed_a, n_a), make(seed_b, n_b)
    before = to_data(a), to_data(b)
    children = CROSSOVERS[name](a, b, rng=np.random.default_rng(op_seed), config=CONFIG, specs=SPECS)
    assert (to_data(a), to_data(b)) == before
    assert len(children) == 2
    for child in children:
        assert_valid(child)


@given(seed=seeds, n=sizes)
def test_genome_data_round_trips_exactly(seed: int, n: int) -> None:
    genome = make(seed, n)
    assert to_data(from_data(to_data(genome))) == to_data(genome)


@given(seed=seeds, n=sizes)
def test_fsa_conversion_round_trips(seed: int, n: int) -> None:
    fsa = genome_to_fsa(make(seed, n))
    assert genome_to_fsa(fsa_to_genome(fsa)) == fsa


def test_state_names_are_stable_and_readable() -> None:
    fsa = genome_to_fsa(make(7, 10))
    for state in fsa.states:
        skill, _, number = state.name.rpartition("_")
        assert skill == state.skill and number.isdigit()


def test_mutation_is_deterministic_for_a_seed() -> None:
    genome = make(3, 10)
    one = MUTATIONS["pipeline"](genome, rng=np.random.default_rng(5), config=CONFIG, specs=SPECS)
    two = MUTATIONS["pipeline"](genome, rng=np.random.default_rng(5), config=CONFIG, specs=SPECS)
    assert to_data(one) == to_data(two)


def test_mutations_change_genomes_over_many_draws() -> None:
    genome = make(11, 10)
    rng = np.random.default_rng(0)
    for name, op in MUTATIONS.items():
        changed = sum(to_data(op(genome, rng=rng, config=CONFIG, specs=SPECS)) != to_data(genome)
                      for _ in range(30))
        assert changed > 0, name


def test_add_node_respects_the_size_cap() -> None:
    config = EvolutionConfig(max_states=3, initial_states=3)
    genome = make(1, 3)
    rng = np.random.default_rng(0)
    for _ in range(20):
        genome = MUTATIONS["add_node"](genome, rng=rng, config=config, specs=SPECS)
        assert len(genome) <= 3


def test_params_mutation_stays_in_the_unit_interval() -> None:
    config = EvolutionConfig(sigma=5.0)
    genome = make(2, 12)
    rng = np.random.default_rng(1)
    for _ in range(50):
        genome = MUTATIONS["params"](genome, rng=rng, config=config, specs=SPECS)
        for node in genome.states():
            assert all(0.0 <= p <= 1.0 for p in genome.params(node))


def test_tournament_prefers_lower_fitness() -> None:
    fitness = np.array([5.0, 0.1, 3.0, 4.0])
    rng = np.random.default_rng(0)
    picks = [select_tournament(fitness, rng=rng, size=4) for _ in range(200)]
    assert picks.count(1) > 100


def test_roulette_favours_lower_fitness_and_handles_ties() -> None:
    rng = np.random.default_rng(0)
    picks = [select_roulette(np.array([2.0, 0.0]), rng=rng) for _ in range(200)]
    assert picks.count(1) > 150
    assert select_roulette(np.array([1.0, 1.0]), rng=rng) in (0, 1)


def scrambled(genome: Genome) -> Genome:
    """The same genome with its graph built in reverse insertion order."""
    import networkx as nx

    graph = nx.MultiDiGraph(**genome.graph.graph)
    graph.add_nodes_from(reversed(list(genome.graph.nodes(data=True))))
    graph.add_edges_from(reversed(list(genome.graph.edges(keys=True))))
    return Genome(graph, genome.start)


@pytest.mark.parametrize("name", sorted(MUTATIONS))
@given(seed=seeds, n=sizes, op_seed=seeds)
@settings(max_examples=30)
def test_mutation_depends_on_the_genome_not_on_graph_insertion_order(name, seed, n, op_seed) -> None:
    genome = make(seed, n)
    results = [MUTATIONS[name](g, rng=np.random.default_rng(op_seed), config=CONFIG, specs=SPECS)
               for g in (genome, scrambled(genome), from_data(to_data(genome)))]
    assert to_data(results[0]) == to_data(results[1]) == to_data(results[2])


@given(seed_a=seeds, seed_b=seeds, op_seed=seeds)
@settings(max_examples=30)
def test_crossover_depends_on_the_genomes_not_on_graph_insertion_order(seed_a, seed_b, op_seed) -> None:
    a, b = make(seed_a, 10), make(seed_b, 10)
    plain = crossover_subgraph(a, b, rng=np.random.default_rng(op_seed), config=CONFIG, specs=SPECS)
    mixed = crossover_subgraph(scrambled(a), scrambled(b), rng=np.random.default_rng(op_seed),
                               config=CONFIG, specs=SPECS)
    assert [to_data(c) for c in plain] == [to_data(c) for c in mixed]


def test_the_engine_breeds_with_the_operators_the_config_names(monkeypatch) -> None:
    from fsa_evolve.config import make_config
    from fsa_evolve.engine import Engine
    from fsa_evolve.executors import SerialExecutor
    from fsa_evolve.tasks import get_task

    calls = []

    def counting(genome, *, rng, config, specs):
        calls.append(len(genome))
        return genome

    monkeypatch.setitem(MUTATIONS, "counting", counting)
    config = make_config({"mutation": "counting", "p_crossover": 0.0, "population": 6, "generations": 2,
                          "trials": 1, "target_fitness": None}, source="test")
    Engine(get_task("reach"), config, seed=1, executor=SerialExecutor()).run()
    assert len(calls) == config.population - config.elitism  # every bred child of generation 1, once


def test_an_operator_name_not_in_its_registry_is_refused_with_the_choices() -> None:
    from fsa_evolve.config import make_config
    from fsa_evolve.errors import InputError

    with pytest.raises(InputError) as caught:
        make_config({"crossover": "uniform"}, source="my.yaml")
    assert str(caught.value) == "my.yaml: crossover: 'uniform' is not one of subgraph"
