"""The engine and the evolve command: reproducibility, checkpoints, kill and resume, bad input."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conftest import assert_one_line_error, cli
from fsa_evolve.checkpoint import load_checkpoint, save_checkpoint
from fsa_evolve.config import make_config
from fsa_evolve.engine import Engine
from fsa_evolve.errors import InputError
from fsa_evolve.executors import SerialExecutor
from fsa_evolve.tasks import get_task

SMALL = ["--task", "grasp", "--generations", "12", "--population", "30", "--trials", "4"]


def outputs(run: Path) -> dict[str, bytes]:
    return {name: (run / name).read_bytes() for name in ("best.yaml", "stats.jsonl", "run.json")}


def test_the_same_seed_gives_the_same_run_in_process() -> None:
    task = get_task("grasp")
    config = make_config({"population": 20, "generations": 6, "trials": 3}, source="test")
    runs = [Engine(task, config, seed=s, executor=SerialExecutor()).run() for s in (3, 3, 4)]
    assert runs[0].history == runs[1].history
    assert runs[0].best == runs[1].best
    assert runs[0].history != runs[2].history


def test_one_worker_and_two_workers_give_identical_files(tmp_path: Path) -> None:
    one, two = tmp_path / "one", tmp_path / "two"
    cli("evolve", *SMALL, "--seed", "9", "--out", str(one), "--workers", "1", check=True)
    cli("evolve", *SMALL, "--seed", "9", "--out", str(two), "--workers", "2", check=True)
    assert outputs(one) == outputs(two)
    rows = [json.loads(line) for line in (one / "stats.jsonl").read_text().splitlines()]
    assert [r["generation"] for r in rows] == list(range(len(rows)))
    assert (one / "fitness.png").read_bytes().startswith(b"\x89PNG")
    assert (one / "best.png").read_bytes().startswith(b"\x89PNG")


LONG = ["--task", "grasp", "--generations", "60", "--population", "100", "--trials", "10"]


@pytest.fixture(scope="module")
def endless_config(tmp_path_factory) -> Path:
    """No target and no stall rule: a run that goes all its generations, long enough to kill."""
    path = tmp_path_factory.mktemp("config") / "endless.yaml"
    path.write_text("target_fitness: null\nstall_generations: null\n")
    return path


@pytest.fixture(scope="module")
def reference_run(tmp_path_factory, endless_config) -> Path:
    out = tmp_path_factory.mktemp("reference") / "run"
    cli("evolve", *LONG, "--seed", "21", "--config", str(endless_config), "--out", str(out), check=True)
    return out


def _start(out: Path, config: Path, *extra: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "fsa_evolve", "evolve", *LONG, "--seed", "21",
                             "--config", str(config), "--out", str(out), *extra],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)


def _generation(out: Path) -> int:
    """The generation of the run's checkpoint; -1 while there is none."""
    try:
        return json.loads((out / "checkpoint.json").read_text())["payload"]["generation"]
    except (FileNotFoundError, json.JSONDecodeError, KeyError):
        return -1


def _wait_for_generation(out: Path, at_least: int, proc: subprocess.Popen, timeout: float = 120) -> int:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        assert proc.poll() is None, "the run ended before it could be interrupted"
        generation = _generation(out)
        if generation >= at_least:
            return generation
        time.sleep(0.01)
    raise AssertionError("no checkpoint appeared in time")


def test_a_run_killed_twice_resumes_to_the_uninterrupted_result(tmp_path, endless_config, reference_run) -> None:
    out = tmp_path / "run"
    clocks = []
    for at_least, extra in ((3, ()), (20, ("--resume",))):
        proc = _start(out, endless_config, *extra)
        try:
            _wait_for_generation(out, at_least, proc)
            os.killpg(proc.pid, signal.SIGKILL)
        finally:
            proc.wait(timeout=30)
        assert proc.returncode == -signal.SIGKILL
        json.loads((out / "checkpoint.json").read_text())  # whole, never half-written
        clocks.append(json.loads((out / "clock.json").read_text())["seconds"])
    cli("evolve", *LONG, "--seed", "21", "--config", str(endless_config), "--out", str(out), "--resume",
        check=True)
    assert outputs(out) == outputs(reference_run)
    summary = json.loads((out / "summary.json").read_text())
    assert clocks[0] < clocks[1]  # the second process went on from the first one's clock
    assert summary["resumed"] and summary["seconds_before"] == clocks[1] < summary["seconds"]


def test_a_run_directory_in_use_refuses_a_second_writer_until_its_run_dies(tmp_path, endless_config,
                                                                           reference_run) -> None:
    """Two resumes of one directory would write its generations twice: the second is refused while
    the first lives, and the kernel frees the directory the moment the first is killed."""
    out = tmp_path / "run"
    first = _start(out, endless_config)
    try:
        _wait_for_generation(out, 3, first)
        second = cli("evolve", *LONG, "--seed", "21", "--config", str(endless_config), "--out", str(out), "--resume")
        assert_one_line_error(second, str(out), f"another process (pid {first.pid}) is writing this run directory")
        report = cli("report", str(out), "--out", str(out), "--trials", "5")
        assert_one_line_error(report, str(out), f"another process (pid {first.pid}) is writing this run directory")
        os.killpg(first.pid, signal.SIGKILL)
    finally:
        first.wait(timeout=30)
    cli("evolve", *LONG, "--seed", "21", "--config", str(endless_config), "--out", str(out), "--resume",
        check=True)
    assert outputs(out) == outputs(reference_run)
    lines = (out / "stats.jsonl").read_text().splitlines()
    assert [json.loads(line)["generation"] for line in lines] == list(range(len(lines)))


def _pool_workers(main_pid: int) -> list:
    """The pool's worker processes of a command: what its forkserver forked."""
    import psutil

    return [p for p in psutil.Process(main_pid).children(recursive=True)
            if "forkserver" in " ".join(p.parent().cmdline()) and "forkserver" in " ".join(p.cmdline())]


def test_a_pool_worker_killed_at_random_moments_costs_nothing_of_the_run(tmp_path, endless_config,
                                                                        reference_run) -> None:
    """A worker that dies (the out-of-memory killer, a kill -9) breaks the pool: a new pool runs
    the batch again and the run ends as an uninterrupted one, file for file."""
    import numpy as np

    out = tmp_path / "run"
    proc = _start(out, endless_config, "--workers", "2")
    rng = np.random.default_rng(5)
    try:
        for at_least in (2, 9, 25):
            _wait_for_generation(out, at_least, proc)
            time.sleep(rng.uniform(0, 0.3))  # a random moment within the generation
            workers, deadline = _pool_workers(proc.pid), time.monotonic() + 60
            while not workers and time.monotonic() < deadline:  # a pool being started again
                time.sleep(0.05)
                workers = _pool_workers(proc.pid)
            assert workers, "no pool workers to kill"
            workers[int(rng.integers(len(workers)))].kill()
        assert proc.wait(timeout=300) == 0, proc.stderr.read()
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
    assert outputs(out) == outputs(reference_run)


def test_an_evolution_that_finds_nothing_says_so_and_exits_1(tmp_path) -> None:
    done = cli("evolve", "--task", "stack", "--generations", "1", "--population", "4", "--trials", "1",
               "--out", str(tmp_path / "run"))
    assert done.returncode == 1, (done.returncode, done.stderr)
    assert "confirmed on" not in done.stdout
    # stack's target_success races the finalists to the race's last stage, 1,000 scenarios
    assert "not confirmed: the best FSA" in done.stderr and "succeeded on none of 1000 fresh scenarios" in done.stderr
    assert json.loads((tmp_path / "run" / "summary.json").read_text())["confirmation"]["successes"] == 0


def _gone_within(processes: list, timeout: float) -> list:
    """The processes of ``processes`` still alive after up to ``timeout`` seconds."""
    import psutil

    _, alive = psutil.wait_procs(processes, timeout=timeout)
    return [p for p in alive if p.is_running() and p.status() != psutil.STATUS_ZOMBIE]


def test_a_killed_or_terminated_run_leaves_no_worker_behind_and_resumes(tmp_path, endless_config,
                                                                       reference_run) -> None:
    """Only the command's own process is signalled (as a shell's kill does): after SIGKILL its
    pool's workers, the forkserver and the resource tracker end too; SIGTERM stops the run as
    Ctrl-C does, status 130 and the checkpoint kept. The run then resumes to the result of one
    uninterrupted run."""
    import psutil

    out = tmp_path / "run"
    for at_least, sig, extra in ((2, signal.SIGKILL, ()), (6, signal.SIGTERM, ("--resume",))):
        proc = _start(out, endless_config, "--workers", "2", *extra)
        try:
            _wait_for_generation(out, at_least, proc)
            family = psutil.Process(proc.pid).children(recursive=True)
            assert len(family) >= 4, family  # two workers, the forkserver, the resource tracker
            os.kill(proc.pid, sig)
            _, err = proc.communicate(timeout=60)
        finally:
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait(timeout=30)
        assert _gone_within(family, 20) == []
        if sig == signal.SIGKILL:
            assert proc.returncode == -signal.SIGKILL
        else:
            assert proc.returncode == 130, err
            assert err.strip().splitlines() == [f"fsa-evolve: interrupted; the last checkpoint is {out / 'checkpoint.json'}."
                                                f" Continue with the same arguments and --out {out} --resume"], err
    cli("evolve", *LONG, "--seed", "21", "--config", str(endless_config), "--out", str(out), "--resume",
        check=True)
    assert outputs(out) == outputs(reference_run)


@pytest.mark.slow
def test_twelve_kills_at_random_moments_resume_to_the_uninterrupted_result(tmp_path, endless_config,
                                                                          reference_run) -> None:
    """SIGKILL 12 times in a row at random moments (during start-up, mid-generation, mid-write),
    resuming in between: the checkpoint is always whole and the end is the uninterrupted run's.
    Every other kill first waits for a generation newer than the last one killed (so the kills
    spread over generations however slow the machine is), then waits its random delay."""
    import numpy as np

    out = tmp_path / "run"
    delays = np.random.default_rng(20).uniform(0.3, 2.5, size=12)
    generations = []
    for k, delay in enumerate(delays):
        proc = _start(out, endless_config, *(("--resume",) if (out / "checkpoint.json").exists() else ()))
        try:
            if k % 2 == 1:
                newer = generations[-1] + 1 if generations else 0
                deadline = time.monotonic() + 120
                while proc.poll() is None and _generation(out) < newer and time.monotonic() < deadline:
                    time.sleep(0.01)
                delay /= 5
            time.sleep(float(delay))
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)
        finally:
            proc.wait(timeout=30)
        assert proc.returncode in (0, -signal.SIGKILL)  # 0: the run had just ended by itself
        if (out / "checkpoint.json").exists():
            generations.append(json.loads((out / "checkpoint.json").read_text())["payload"]["generation"])
    cli("evolve", *LONG, "--seed", "21", "--config", str(endless_config), "--out", str(out), "--resume",
        check=True)
    assert outputs(out) == outputs(reference_run)
    assert generations == sorted(generations) and len(set(generations)) > 3  # the kills hit many generations


def test_ctrl_c_keeps_the_checkpoint_and_says_how_to_resume(tmp_path, endless_config, reference_run) -> None:
    out = tmp_path / "run"
    proc = _start(out, endless_config)
    try:
        _wait_for_generation(out, 5, proc)
        proc.send_signal(signal.SIGINT)
        _, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == 130
    assert "--resume" in stderr and "Traceback" not in stderr
    cli("evolve", *LONG, "--seed", "21", "--config", str(endless_config), "--out", str(out), "--resume",
        check=True)
    assert outputs(out) == outputs(reference_run)


def test_resuming_a_finished_run_changes_nothing(tmp_path) -> None:
    out = tmp_path / "run"
    cli("evolve", *SMALL, "--out", str(out), check=True)
    before = outputs(out)
    assert json.loads((out / "summary.json").read_text())["seconds_before"] == 0
    (out / "clock.json").unlink()  # a run directory from before runs kept a clock
    cli("evolve", *SMALL, "--out", str(out), "--resume", check=True)
    assert outputs(out) == before
    assert json.loads((out / "summary.json").read_text())["seconds_before"] is None  # the time before: not known


def _checkpointed_run(tmp_path: Path) -> Path:
    out = tmp_path / "run"
    cli("evolve", *SMALL, "--out", str(out), check=True)
    return out


@pytest.mark.parametrize("damage, message", [
    (lambda text: text[: len(text) // 2], "truncated"),
    (lambda text: text.replace('"generation":', '"generation":1', 1), "checksum does not match"),
    (lambda text: '{"format": "pyevolve", "payload": {}}', "not an fsa_evolve checkpoint"),
    (lambda text: text.replace('"version":1', '"version":99', 1), "version 99 is not supported"),
    (lambda text: "", "truncated"),
])
def test_a_damaged_checkpoint_is_refused_whole(tmp_path, damage, message) -> None:
    out = _checkpointed_run(tmp_path)
    checkpoint = out / "checkpoint.json"
    checkpoint.write_text(damage(checkpoint.read_text()))
    done = cli("evolve", *SMALL, "--out", str(out), "--resume")
    assert_one_line_error(done, str(checkpoint), message)


def test_a_checkpoint_of_another_run_is_refused(tmp_path) -> None:
    out = _checkpointed_run(tmp_path)
    done = cli("evolve", *SMALL[:-2], "--trials", "5", "--seed", "2", "--out", str(out), "--resume")
    assert_one_line_error(done, "different run", "seed", "config.trials")


def test_a_checkpoint_with_a_broken_genome_is_refused(tmp_path) -> None:
    out = _checkpointed_run(tmp_path)
    task = get_task("grasp")
    engine = Engine(task, make_config({"population": 30, "generations": 12, "trials": 4},
                                      source="t", base=make_config(task.defaults, source="t")),
                    seed=1, executor=SerialExecutor())
    state = load_checkpoint(out / "checkpoint.json", run=engine.identity, specs=engine.specs)
    entry = next(e for e in state.population[0]["states"] if e[2])  # [id, skill, params, transitions]
    entry[2] = [7.0] * len(entry[2])
    save_checkpoint(out / "checkpoint.json", engine.identity, state)
    with pytest.raises(InputError, match=f"genome 0: state {entry[0]} has a parameter outside"):
        load_checkpoint(out / "checkpoint.json", run=engine.identity, specs=engine.specs)


def test_an_existing_run_is_never_overwritten(tmp_path) -> None:
    out = _checkpointed_run(tmp_path)
    before = outputs(out)
    assert_one_line_error(cli("evolve", *SMALL, "--out", str(out)), str(out), "already holds a run")
    assert outputs(out) == before


def test_without_out_each_run_gets_a_new_directory(tmp_path) -> None:
    for _ in range(2):
        cli("evolve", *SMALL, cwd=tmp_path, check=True)
    assert sorted(p.name for p in (tmp_path / "runs").iterdir()) == ["grasp-s1-001", "grasp-s1-002"]


@pytest.mark.parametrize("args, fragments", [
    (["evolve", "--population", "0"], ["--population", "below 1"]),
    (["evolve", "--seed", "-3"], ["--seed", "negative"]),
    (["evolve", "--workers", "many"], ["--workers", "'many' is not a number of workers"]),
    (["evolve", "--workers", "1000000"], ["--workers", f"1,000,000 processes on a {os.cpu_count()}-core machine; "
                                          f"at most {4 * os.cpu_count()} (4 per core)"]),
    (["evolve", "--workers", "local:1000000"], ["--workers", "1,000,000 processes"]),
    (["evolve", "--population", "1000000000"], ["--population", "1,000,000,000 is above the cap of 100,000"]),
    (["evolve", "--trials", "100001"], ["--trials", "100,001 is above the cap of 100,000"]),
    (["evolve", "--task", "juggle"], ["--task", "unknown task 'juggle'; tasks: grasp"]),
    (["evolve", "--resume"], ["--resume", "--out"]),
    (["evolve", "--population", "2", "--generations", "1"], ["elitism 2 must be below population 2"]),
    (["fly"], ["invalid choice: 'fly'"]),
    ([], ["required"]),
    (["evaluate"], ["required: fsa"]),
])
def test_bad_arguments_are_one_line_and_status_2(tmp_path, args, fragments) -> None:
    assert_one_line_error(cli(*args, cwd=tmp_path), *fragments)


@pytest.mark.parametrize("text, fragments", [
    ("popluation: 5\n", ["popluation", "unknown key 'popluation'; keys:"]),
    ("trials: 2.5\n", ["trials", "not a whole number"]),
    ("max_states: 5000\n", ["max_states", "5,000 is above the cap of 1,000"]),
    ("p_crossover: 1.5\n", ["p_crossover", "not a probability"]),
    ("selection: lottery\n", ["selection", "tournament, roulette"]),
    ("[1, 2]\n", ["a config is a mapping"]),
    ("trials: [\n", ["line 2", "not valid YAML"]),
])
def test_a_bad_config_file_is_one_line(tmp_path, text, fragments) -> None:
    config = tmp_path / "config.yaml"
    config.write_text(text)
    assert_one_line_error(cli("evolve", "--config", str(config), cwd=tmp_path), str(config), *fragments)


def test_the_shipped_config_file_loads(tmp_path) -> None:
    root = Path(__file__).resolve().parents[1]
    done = cli("evolve", "--task", "grasp", "--config", str(root / "config" / "grasp.yaml"), "--generations", "10",
               "--population", "20", "--out", str(tmp_path / "r"), check=True)
    assert "evolved an FSA" in done.stdout
    # the hint names the launch file's real arguments and an absolute path
    launch = (root / "launch" / "executive.launch").read_text()
    assert '<arg name="fsa"/>' in launch and '<arg name="task" default=' in launch
    assert f"roslaunch fsa_evolve executive.launch fsa:={(tmp_path / 'r' / 'best.yaml').resolve()} task:=grasp" \
        in done.stdout


@pytest.mark.parametrize("name", ["grasp", "reach", "move_to_grasp", "stack", "stack_flat", "stack_approach",
                                  "stack_approach_flat"])
def test_the_shipped_config_file_is_the_task_defaults_written_out(name: str) -> None:
    """config/<task>.yaml is made from the task (bench/make_reference.py; test_docs checks it is
    current): loaded over nothing but the shared defaults it gives the task's settings."""
    from fsa_evolve.config import EvolutionConfig, load_config_file

    task = get_task(name)
    root = Path(__file__).resolve().parents[1]
    shipped = load_config_file(root / "config" / f"{name}.yaml", base=EvolutionConfig())
    assert shipped == make_config(task.defaults, source="defaults")


def test_an_out_path_that_is_a_file_is_one_line(tmp_path) -> None:
    blocker = tmp_path / "a_file"
    blocker.write_text("mine")
    assert_one_line_error(cli("evolve", *SMALL, "--out", str(blocker)), str(blocker), "File exists")
    assert blocker.read_text() == "mine"


def test_a_picture_that_cannot_be_written_is_one_line(tmp_path) -> None:
    root = Path(__file__).resolve().parents[1]
    done = cli("show", str(root / "bench" / "grasp_solution.yaml"), "--png", "/proc/no/such/dir/fsa.png")
    assert_one_line_error(done, "/proc/no")


@pytest.mark.parametrize("edit, message", [
    (lambda p: p.update(rng_state={"bit_generator": "PCG64", "state": "junk"}), "rng_state is not a PCG64 state"),
    (lambda p: p["scores"].__setitem__(0, [0.5, 1]), "scores[0] is not 5 numbers"),
    (lambda p: p["scores"].__setitem__(0, [0.5, 1, 3, 2, 0]), "scores[0] counts 0 trials"),
])
def test_an_edited_checkpoint_with_a_valid_checksum_is_still_checked(tmp_path, edit, message) -> None:
    from fsa_evolve.checkpoint import _digest

    out = _checkpointed_run(tmp_path)
    path = out / "checkpoint.json"
    document = json.loads(path.read_text())
    edit(document["payload"])
    document["payload"]["finished"] = False
    document["sha256"] = _digest(document["payload"])
    path.write_text(json.dumps(document))
    assert_one_line_error(cli("evolve", *SMALL, "--out", str(out), "--resume"), str(path), message)


def test_a_checkpoint_from_before_a_setting_existed_resumes_with_its_default(tmp_path) -> None:
    task = get_task("grasp")
    config = make_config({"population": 10, "generations": 3, "trials": 2}, source="test")
    engine = Engine(task, config, seed=3, executor=SerialExecutor())
    state = engine._generation(engine.initial_state())
    older = {**engine.identity, "config": {k: v for k, v in engine.identity["config"].items()
                                           if k not in ("mutation", "crossover")}}
    save_checkpoint(tmp_path / "checkpoint.json", older, state)
    again = load_checkpoint(tmp_path / "checkpoint.json", run=engine.identity, specs=engine.specs)
    assert again.scores == state.scores and again.population == json.loads(json.dumps(state.population))
    assert again.scores[0].states == state.scores[0].states  # read back as named scores
    other = Engine(task, make_config({"mutation": "params"}, source="test", base=config), seed=3,
                   executor=SerialExecutor())
    with pytest.raises(InputError, match=r"differs in config\.mutation\)"):
        load_checkpoint(tmp_path / "checkpoint.json", run=other.identity, specs=engine.specs)


def test_a_disk_that_fills_up_mid_run_is_one_line_naming_the_file(tmp_path) -> None:
    """A file-size limit stands in for a full disk: the write fails with no file in the error
    (EFBIG, as ENOSPC), and the one line names the file being written."""
    import resource

    def limit() -> None:
        resource.setrlimit(resource.RLIMIT_FSIZE, (20_000, 20_000))

    out = tmp_path / "run"
    done = subprocess.run([sys.executable, "-m", "fsa_evolve", "evolve", *SMALL, "--out", str(out)],
                          capture_output=True, text=True, timeout=300, preexec_fn=limit)
    errors = [line for line in done.stderr.splitlines() if not line.startswith("generation ")]  # the progress lines
    assert done.returncode == 2 and len(errors) == 1 and "Traceback" not in done.stderr, done.stderr
    assert errors[0].startswith(f"fsa-evolve: error: {out}/") and errors[0].endswith(": File too large"), errors
    json.loads((out / "run.json").read_text())  # what was written before is whole
