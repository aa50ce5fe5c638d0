"""Go through a passage of two doors, reusing the evolved door FSA as one skill.

The door FSA (``fsa/door.yaml``, evolved by the door task) opens the door ahead; ``walk``
goes through an open door to the next one. The new FSA only has to chain them and retry: the
door's own skills stay inside the reused FSA, which the new task offers as the skill
``fsa:door.yaml``.
"""

from __future__ import annotations

from pathlib import Path

from fsa_evolve.api import Episode, Skill, SkillLibrary, SkillSpec, Task, fsa_skill

from door_task.task import SKILLS as DOOR_SKILLS, DoorWorld, score as door_score

DOOR_FSA = Path(__file__).resolve().parent / "fsa" / "door.yaml"


class Passage:
    """Doors one after another; the door skills act on the one ahead (``ahead``)."""

    def __init__(self, doors: list[DoorWorld]) -> None:
        self.doors = doors
        self.at = 0  # the door ahead; len(doors) once through the last

    @property
    def ahead(self) -> DoorWorld:
        return self.doors[min(self.at, len(self.doors) - 1)]

    def __getattr__(self, name: str):  # what a door skill reads of the door ahead
        if name in ("doors", "at"):
            raise AttributeError(name)
        return getattr(self.ahead, name)

    def __setattr__(self, name: str, value) -> None:  # ... and what it changes
        if name in ("doors", "at"):
            object.__setattr__(self, name, value)
        else:
            setattr(self.ahead, name, value)

    @classmethod
    def random(cls, rng) -> "Passage":
        return cls([DoorWorld.random(rng), DoorWorld.random(rng)])


def walk(values, world, blackboard, rng):
    """Walk through the door ahead if it is open (and let go of its handle); else bump into it."""
    if world.at < len(world.doors) and world.ahead.opened:
        world.ahead.holding = False
        world.at += 1
        blackboard.pop("handle_height", None)
        return "through"
    return "blocked"


WALK = Skill(SkillSpec("walk", ("through", "blocked"), doc=walk.__doc__), walk)


def make_task() -> Task:
    """The passage with the evolved door FSA as a skill, beside ``walk``."""
    library = SkillLibrary.of([fsa_skill(DOOR_FSA, DOOR_SKILLS), WALK])
    return Task("passage", "go through two doors, opening each with the evolved door FSA", library,
                Passage.random, score, defaults=DEFAULTS)


def make_flat_task() -> Task:
    """The same passage with the door's own skills instead of the evolved FSA."""
    library = SkillLibrary.of([*DOOR_SKILLS.skills.values(), WALK])
    return Task("passage_flat", "go through two doors with the door's skills, no evolved FSA", library,
                Passage.random, score, defaults={**DEFAULTS, "budget": 40, "initial_states": 6})


DEFAULTS = {"population": 40, "generations": 100, "trials": 10, "budget": 12, "initial_states": 3,
            "target_fitness": 0.02}


def score(world: Passage, episode: Episode) -> tuple[float, bool]:
    """0 for both doors passed and an FSA that says so; 0.2 for both passed without the claim;
    else up to 1 by the doors still to pass, the door ahead scored as the door task does."""
    n = len(world.doors)
    if world.at == n:
        return (0.0, True) if episode.outcome == "succeeded" else (0.2, False)
    ahead = door_score(world.ahead, episode)[0]
    return 0.2 + 0.8 * (n - world.at - 1 + ahead) / n, False
