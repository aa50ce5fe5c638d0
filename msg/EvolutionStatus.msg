# Progress of an offline evolution, one message per generation.
string task
uint32 seed
uint32 generation
uint32 generations      # the generation cap
uint64 evaluations      # individuals evaluated so far
float64 best_fitness    # this generation's best (minimised; 0 is a clean success)
float64 mean_fitness
float64 best_so_far
float64 best_success_rate
uint32 best_states
