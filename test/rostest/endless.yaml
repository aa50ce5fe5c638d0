# A run that always goes all its generations (no target, no stall rule): long enough to watch.
target_fitness: null
stall_generations: null
