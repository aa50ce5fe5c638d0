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
float64 elapsed                 # seconds since this process started the run
float64 evaluations_per_second  # over this process's generations
float64 seconds_left            # at most, to the generation cap (the run may stop sooner); -1 unknown
bool finished                   # the run has ended (stop_reason says why)
string stop_reason
string champion                 # the best FSA so far, as an FSA file's YAML text
float64[] history_best          # best_fitness of every generation so far, from generation 0 (a late viewer's curve)
float64[] history_mean
# The champion on the run's fixed held-out scenarios (every holdout_every generations, and at
# the end the champion the run returns): what it really does, beside its noisy fitness.
int32 holdout_generation        # the generation of the last measurement; -1: none yet
uint32 holdout_trials
uint32 holdout_successes
float64 holdout_success_rate
float64[] holdout_ci95          # its 95 % Wilson interval: [low, high]
