"""A script that builds its task in place (closures, nothing a worker could import by name),
registers a mutation of its own, and evolves the task with it through fsa_evolve.api on the
executor named on its command line."""

import json
import sys

from fsa_evolve.api import ParamSpec, Skill, SkillLibrary, SkillSpec, Task, evaluate, evolve, register_mutation


def build(threshold: float) -> Task:
    class World:
        def __init__(self, rng):
            self.light = rng.uniform(0.0, 1.0)
            self.on = False

    def sense(values, world, board, rng):
        board["dark"] = world.light < 0.5
        return "dark" if board["dark"] else "bright"

    def switch(values, world, board, rng):
        if values[0] > threshold and rng.random() < 0.9:
            world.on = True
            return "succeeded"
        return "failed"

    def score(world, episode):
        wanted = world.light < 0.5
        ok = world.on == wanted and episode.outcome == "succeeded"
        return (0.0 if ok else 1.0), ok

    library = SkillLibrary.of([Skill(SkillSpec("sense", ("dark", "bright")), sense),
                               Skill(SkillSpec("switch", ("succeeded", "failed"), (ParamSpec("press", 0, 1),)),
                                     switch)])
    return Task("lamp", "switch the lamp on when dark", library, World, score,
                defaults={"population": 24, "generations": 8, "trials": 6, "budget": 8})


def press_harder(genome, *, rng, config, specs):
    """A copy whose switches press a random amount harder (never past 1)."""
    child = genome.copy()
    for node in child.states():
        if child.skill(node) == "switch":
            (press,) = child.params(node)
            child.graph.nodes[node]["params"] = (min(1.0, press + float(rng.uniform(0.0, 0.3))),)
    return child


register_mutation("press_harder", press_harder)


if __name__ == "__main__":
    workers = sys.argv[1] if sys.argv[1].startswith("local:") else int(sys.argv[1])
    task = build(0.6)
    result = evolve(task, seed=4, config={"mutation": "press_harder"}, workers=workers, out=sys.argv[2])
    summary = evaluate(task, result.best, trials=60, workers=workers)
    print(json.dumps({"states": len(result.best), "history": result.history, "evaluation": summary}))
