# The stack task with a 60-step budget (python bench/seeds.py stack --config bench/configs/stack-budget60.yaml);
# every other setting is the task's default (config/stack.yaml).
budget: 60
