# Evolution settings for the 'stack' task (fsa-evolve evolve --task stack --config config/stack.yaml).
# These are the task's built-in defaults written out; flags such as --population override them.
population: 100
generations: 300
elitism: 2
selection: tournament      # or roulette
tournament_size: 3
trials: 20                 # scenarios per evaluation; fresh ones every generation
budget: 40                 # steps per episode before 'timeout'
initial_states: 12
max_states: 40
mutation: pipeline         # operators by name (fsa_evolve.operators.MUTATIONS, CROSSOVERS)
crossover: subgraph
p_crossover: 0.2
p_add_node: 0.2
p_delete_node: 0.1
p_mutate_node: 0.1
p_big_change: 0.25
p_new_start: 0.05
sigma: 0.05
size_penalty: 0.002        # fitness added per state
target_fitness: 0.03       # must also hold on 100 fresh scenarios before the run stops
stall_generations: 150
target_success: null       # a success rate turns on the staged stop rule (up to 3,000 fresh scenarios)
target_margin: 0.02        # the stop test passes an FSA above target_success - target_margin (0: the target)
holdout_every: 10          # re-test the best so far on fixed held-out scenarios this often (null: never)
holdout_trials: 100
islands: 1                 # populations evolving apart, passing their best on every migration_every generations
migration_every: 10
restart_after: null        # stalled generations before the population restarts from the best so far
resample: false            # elites keep their trials; the best so far is the genome that leads on them
