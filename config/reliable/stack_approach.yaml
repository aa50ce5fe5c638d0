# Evolution of 'stack_approach' that a single run can rely on
# (fsa-evolve evolve --task stack_approach --config config/reliable/stack_approach.yaml): the task's
# defaults (20 scenarios per evaluation), except that the run stops only when its stop test is
# sure the FSA stacks 98 % of the time or more, and a stall does not end it.
# docs/results.md measures it on 20 seeds no one tuned to.
target_success: 0.98
target_margin: 0.0
stall_generations: null
