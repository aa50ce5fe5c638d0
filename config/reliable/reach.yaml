# Evolution of 'reach' that a single run can rely on (fsa-evolve evolve --task reach --config config/reliable/reach.yaml):
# the task's defaults, except that each evaluation is over 20 scenarios, the run stops only when
# its stop test is sure the FSA succeeds 95 % of the time or more, and a stall does not end it.
# docs/results.md measures it on 20 seeds no one tuned to.
trials: 20
target_success: 0.95
target_margin: 0.0
stall_generations: null
