"""The door task evolved from Python rather than the command line: the plain API, two workers."""

from fsa_evolve.api import evaluate, evolve

from door_task import make_task

if __name__ == "__main__":  # the process pool's workers import this file again
    task = make_task()
    result = evolve(task, seed=1, workers=2, out="runs/door-api")
    print(f"{len(result.best)} states after {result.generations} generations ({result.stop_reason})")
    print(f"success on 500 fresh doors: {evaluate(task, result.best, trials=500)['success_rate']:.1%}")
