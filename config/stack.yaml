# The settings task 'stack' evolves with by default, written out by python bench/make_reference.py
# (the shared defaults of fsa_evolve.config and the task's own, marked). Copy it, change what you
# want and pass it: fsa-evolve evolve --task stack --config FILE. docs/config.md says what each does.
population: 100
generations: 300
elitism: 2
selection: tournament
tournament_size: 3
trials: 20                  # the task's own; shared default 10
budget: 80                  # the task's own; shared default 30
initial_states: 12
max_states: 40
mutation: pipeline
crossover: subgraph
p_crossover: 0.2
p_add_node: 0.2
p_delete_node: 0.1
p_mutate_node: 0.1
p_big_change: 0.25
p_new_start: 0.05
sigma: 0.05
size_penalty: 0.002
target_fitness: 0.03        # the task's own; shared default null
stall_generations: null
target_success: 0.95        # the task's own; shared default null
target_margin: 0.0
resample: false
holdout_every: 10
holdout_trials: 100
islands: 1
migration_every: 10
restart_after: null
