"""``fsa-evolve new-task``: a package of one's own that lists, evolves, passes its own test,
builds with catkin and runs its FSA on the executive; a bad name or a used folder is one line."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from fsa_evolve.ros.processes import roscore, stop_group

FILES = ["CMakeLists.txt", "README.md", "fsa/lights.yaml", "launch/lights.launch", "package.xml",
         "scripts/skill_server.py", "setup.py", "src/lights/__init__.py", "src/lights/server.py",
         "src/lights/task.py", "test/test_lights.py"]
VENV_PYTHON = Path(sys.executable)


def cli(*args: str, cwd: Path, env: dict | None = None, timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "fsa_evolve", *args], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=timeout, start_new_session=True)


def with_src(package: Path) -> dict:
    return {**os.environ, "PYTHONPATH": os.pathsep.join([str(package / "src"), os.environ.get("PYTHONPATH", "")])}


@pytest.fixture(scope="module")
def package(tmp_path_factory) -> Path:
    home = tmp_path_factory.mktemp("new")
    done = cli("new-task", "lights", cwd=home)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("new-task: wrote the package lights in lights/ (11 files):\n"), done.stdout
    return home / "lights"


def test_new_task_writes_every_file_of_the_package_and_names_it_everywhere(package: Path) -> None:
    assert sorted(str(p.relative_to(package)) for p in package.rglob("*") if p.is_file()) == FILES
    assert os.access(package / "scripts" / "skill_server.py", os.X_OK)
    text = "".join((package / name).read_text() for name in FILES)
    assert "@name@" not in text and "<name>lights</name>" in text and "project(lights)" in text


def test_the_new_task_is_listed_by_its_factory(package: Path) -> None:
    done = cli("tasks", "--task", "lights:make_task", cwd=package, env=with_src(package))
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines() == [
        "lights:make_task: turn a light on: find the switch, press it, check the light",
        "  machine outcomes: succeeded, failed (and timeout)",
        "  find_switch: outcomes found, not_found",
        "  press: outcomes pressed, missed, jammed; params force 0..40 N",
        "  check_light: outcomes lit, dark"]


def test_the_new_package_passes_its_own_test(package: Path) -> None:
    done = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "test"], cwd=package,
                          env=with_src(package), capture_output=True, text=True, timeout=300, start_new_session=True)
    assert done.returncode == 0 and "2 passed" in done.stdout, done.stdout[-3000:]


@pytest.mark.parametrize("args, message", [
    (["new-task", "Lights"], "fsa-evolve: error: new-task: 'Lights' is not a package name (lowercase letters, "
                             "digits and _, starting with a letter; not a Python keyword)"),
    (["new-task", "class"], "fsa-evolve: error: new-task: 'class' is not a package name (lowercase letters, "
                            "digits and _, starting with a letter; not a Python keyword)"),
    (["new-task", "fsa_evolve"], "fsa-evolve: error: new-task: 'fsa_evolve' would hide a module of the same name; "
                                 "choose another"),
    (["new-task", "lights", "used"], "fsa-evolve: error: used: exists and is not an empty folder; new-task writes "
                                     "a new package only"),
], ids=["capitals", "keyword", "own name", "used folder"])
def test_a_bad_name_or_a_used_folder_is_one_line_and_leaves_everything_as_it_was(
        tmp_path: Path, args: list[str], message: str) -> None:
    (tmp_path / "used").mkdir()
    (tmp_path / "used" / "mine.txt").write_text("mine")
    done = cli(*args, cwd=tmp_path)
    assert (done.returncode, done.stderr.strip()) == (2, message), done
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["mine.txt", "used"]
    assert (tmp_path / "used" / "mine.txt").read_text() == "mine"


def test_an_empty_folder_is_filled(tmp_path: Path) -> None:
    (tmp_path / "here").mkdir()
    done = cli("new-task", "lights", "here", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["here"]  # nothing staged left beside it
    assert (tmp_path / "here" / "src" / "lights" / "task.py").is_file()


@pytest.mark.ros
@pytest.mark.slow
def test_the_new_package_builds_with_catkin_and_its_launch_file_runs_its_fsa_to_succeeded(tmp_path: Path) -> None:
    ws = tmp_path / "ws"
    (ws / "src").mkdir(parents=True)
    assert cli("new-task", "lights", cwd=ws / "src").returncode == 0
    build = subprocess.run(["bash", "-c", f"catkin_make -DPYTHON_EXECUTABLE={VENV_PYTHON}"], cwd=ws,
                           capture_output=True, text=True, timeout=300, start_new_session=True)
    assert build.returncode == 0, build.stdout[-3000:] + build.stderr[-3000:]
    with roscore(tmp_path / "ros") as env:
        launch = subprocess.Popen(["bash", "-c", "source devel/setup.bash --extend && roslaunch lights lights.launch"],
                                  cwd=ws, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                  start_new_session=True)
        try:
            log, _ = launch.communicate(timeout=120)
        finally:
            stop_group(launch)
    assert "executive: lights.yaml: succeeded after" in log, log[-3000:]
    assert "lights_skills: serving find_switch, press, check_light" in log, log[-3000:]
