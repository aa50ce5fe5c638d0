"""A task of one's own, as a user would write it against fsa_evolve's API: greet a visitor
by waving once one is seen; when nobody came, say so."""

from fsa_evolve.skills import ParamSpec, Skill, SkillLibrary, SkillSpec
from fsa_evolve.tasks import Task


class World:
    def __init__(self, rng) -> None:
        self.visitor = rng.random() < 0.8
        self.seen = self.waved = False


def look(values, world, bb, rng):
    if world.visitor and rng.random() < 0.9:
        world.seen = True
        return "succeeded"
    return "failed"


def wave(values, world, bb, rng):
    (strength,) = values
    if world.seen and strength > 0.5 and rng.random() < 0.9:
        world.waved = True
        return "succeeded"
    return "failed"


def score(world, episode):
    if not world.visitor:
        return (0.0, True) if episode.outcome == "failed" else (1.0, False)
    if world.waved and episode.outcome == "succeeded":
        return 0.0, True
    return (0.5 if world.seen else 1.0), False


def make_task() -> Task:
    library = SkillLibrary.of([
        Skill(SkillSpec("look", ("succeeded", "failed"), doc="look for a visitor"), look),
        Skill(SkillSpec("wave", ("succeeded", "failed"), (ParamSpec("strength", 0.0, 1.0),), doc="wave"), wave)])
    return Task("wave", "wave at a visitor once seen", library, World, score,
                defaults={"population": 30, "generations": 15, "trials": 8, "budget": 10})


NOT_A_TASK = dict
