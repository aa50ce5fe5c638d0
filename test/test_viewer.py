"""The live viewer: its model and event stream on their own, then in a real headless Chromium
against a real roscore, skill servers, the executive and an evolution."""

from __future__ import annotations

import http.client
import json
import os
import signal
import subprocess
import sys
import threading
import xmlrpc.client
from pathlib import Path

import pytest
import yaml

from fsa_evolve.browser import chromium, severe_errors, wait_for
from fsa_evolve.errors import FsaEvolveError
from fsa_evolve.fsa_io import load_fsa
from fsa_evolve.live import LiveServer, LiveView
from fsa_evolve.tasks import get_task
from fsa_evolve.ros.processes import param_when_set, roscore, rosrun, stop_group

ROOT = Path(__file__).resolve().parents[1]
REACH = ROOT / "config" / "fsa" / "reach.yaml"
SPECS = get_task("reach").all_skills.specs
FSA = load_fsa(REACH, SPECS)

# Records every value the drawing's highlight takes, in order (a MutationObserver sees each change).
WATCH = """
window.seen = [document.getElementById('fsa').dataset.current];
new MutationObserver((records) => {
  for (const r of records) window.seen.push(r.target.dataset.current);
}).observe(document.getElementById('fsa'), {attributes: true, attributeFilter: ['data-current']});
"""


# --- the model and its stream, without ROS or a browser ---


def test_steps_that_come_before_their_structure_join_the_run_and_stale_status_does_not_move_back() -> None:
    view = LiveView()
    view.stepped(path=[], state="detect_1", outcome="failed", to="push_1", step=1, stamp=10.5)
    view.start_run("reach.yaml", FSA, SPECS, stamp=10.0)
    assert [s["state"] for s in view.run["steps"]] == ["detect_1"] and view.run["current"] == "push_1"
    view.status(state="detect_1", skill="detect", step=0, elapsed=0.1, running=True, stamp=10.2)  # older
    assert view.run["current"] == "push_1"
    view.status(state="detect_1", skill="detect", step=1, elapsed=0.7, running=True, stamp=10.7)
    view.stepped(path=[], state="push_1", outcome="failed", to="detect_1", step=2, stamp=10.6)  # came late
    assert [s["step"] for s in view.run["steps"]] == [1, 2] and view.run["current"] == "detect_1"
    view.stepped(path=[], state="detect_1", outcome="failed", to="push_1", step=3, stamp=10.8)
    view.stepped(path=[], state="push_1", outcome="succeeded", to="succeeded", step=4, stamp=11.0)
    assert view.run["current"] == "@succeeded" and view.run["steps"][-1]["edge"] == "edge:push_1->@succeeded"
    view.status(state="", skill="", step=2, elapsed=1.0, running=False, outcome="succeeded", stamp=11.3)
    assert view.run["outcome"] == "succeeded" and not view.run["running"]
    view.start_run("reach.yaml", FSA, SPECS, stamp=20.0)  # the next run starts clean
    assert view.run["steps"] == [] and view.run["number"] == 2 and view.run["current"] == FSA.start


def test_the_blackboard_shown_is_the_newest_by_stamp_and_each_step_carries_it() -> None:
    view = LiveView()
    view.stepped(path=[], state="detect_1", outcome="succeeded", to="nn_move_1", step=1, stamp=10.5,
                 blackboard={"objects": {"small": [0.6, 0.1]}})
    view.start_run("reach.yaml", FSA, SPECS, stamp=10.0)
    assert view.run["blackboard"] == {"objects": {"small": [0.6, 0.1]}}  # from the step that came first
    view.status(state="detect_1", skill="detect", step=0, elapsed=0.1, running=True, stamp=10.2,
                blackboard={})  # older: not shown
    assert view.run["blackboard"] == {"objects": {"small": [0.6, 0.1]}}
    view.status(state="nn_move_1", skill="nn_move", step=1, elapsed=0.6, running=True, stamp=10.6)  # none carried
    assert view.run["blackboard"] == {"objects": {"small": [0.6, 0.1]}}
    view.stepped(path=[], state="nn_move_1", outcome="succeeded", to="push_1", step=2, stamp=10.9,
                 blackboard={"objects": {}, "moved": True})
    assert view.run["blackboard"] == view.run["steps"][-1]["blackboard"] == {"objects": {}, "moved": True}
    view.start_run("reach.yaml", FSA, SPECS, stamp=20.0)  # the next run starts with an empty one
    assert view.run["blackboard"] == {}


def test_each_state_is_drawn_with_its_id_and_its_parameters_in_units() -> None:
    view = LiveView()
    view.start_run("reach.yaml", FSA, SPECS, stamp=0.0)
    svg = view.run["svg"]
    for name in ("detect_1", "push_1", "nn_move_1", "@succeeded", "@failed"):
        assert f'id="state:{name}"' in svg
    assert 'id="edge:push_1&#45;&gt;@succeeded"' in svg
    push = view.run["states"]["push_1"]
    assert push["skill"] == "push" and push["params"] and push["params"][0].endswith(" m")


def _stream(url: str) -> tuple[http.client.HTTPConnection, http.client.HTTPResponse]:
    host, port = url.split("//")[1].strip("/").split(":")
    connection = http.client.HTTPConnection(host, int(port), timeout=30)
    connection.request("GET", "/events")
    return connection, connection.getresponse()


def _event(response: http.client.HTTPResponse) -> tuple[str, dict]:
    kind, data = "", ""
    while True:
        line = response.readline().decode()
        if line.startswith("event: "):
            kind = line[7:].strip()
        elif line.startswith("data: "):
            data = line[6:]
        elif line == "\n" and kind:
            return kind, json.loads(data)


def test_two_pages_each_get_a_snapshot_then_every_event_in_order() -> None:
    view = LiveView()
    view.start_run("reach.yaml", FSA, SPECS, stamp=0.0)
    server = LiveServer(view, port=0).start()
    try:
        pages = [_stream(server.url) for _ in range(2)]
        for _, response in pages:
            assert response.status == 200 and response.getheader("Content-Type") == "text/event-stream"
            kind, snapshot = _event(response)
            assert kind == "snapshot" and snapshot["run"]["fsa"] == "reach.yaml"
        wait_for(lambda: view.pages == 2, 10, "both pages subscribed")
        view.stepped(path=[], state="detect_1", outcome="failed", to="push_1", step=1, stamp=1.0)
        view.stepped(path=["x"], state="a", outcome="succeeded", to="b", step=1, stamp=1.5)
        for _, response in pages:
            assert _event(response) == ("step", {**view.run["steps"][0]})
            assert _event(response)[1]["path"] == ["x"]
        for connection, _ in pages:
            connection.close()
        page = http.client.HTTPConnection("127.0.0.1", server.server_address[1], timeout=10)
        page.request("GET", "/")
        html = page.getresponse().read().decode()
        assert "viewer.js" in html and "http://" not in html and "https://" not in html  # nothing from outside
        page.request("GET", "/nothing")
        assert page.getresponse().status == 404
        page.close()
    finally:
        server.stop()


def test_a_page_that_stops_reading_is_dropped_not_waited_for(monkeypatch: pytest.MonkeyPatch) -> None:
    import fsa_evolve.live as live

    monkeypatch.setattr(live, "QUEUE", 3)
    view = LiveView()
    sub, _ = view.subscribe()
    view.start_run("reach.yaml", FSA, SPECS, stamp=0.0)
    for k in range(5):
        view.stepped(path=[], state="detect_1", outcome="failed", to="push_1", step=k + 1, stamp=1.0 + k)
    assert sub.dropped and view.pages == 0 and len(view.run["steps"]) == 5


# --- in a real browser, fed by ROS ---


@pytest.mark.ros
def test_the_page_follows_the_executive_step_by_step_and_shows_the_outcome(tmp_path: Path) -> None:
    with roscore(tmp_path / "ros") as env, \
            rosrun(env, tmp_path / "skills.log", "skill_server.py", "_task:=reach", "_seed:=2", "_delay:=0.15"), \
            rosrun(env, tmp_path / "executive.log", "executive.py"), \
            rosrun(env, tmp_path / "viewer.log", "viewer.py", "_port:=0") as viewer, chromium() as page:
        url = param_when_set(env, "/viewer/url", viewer, tmp_path / "viewer.log")
        page.get(url)
        wait_for(lambda: page.find_element("id", "connection").text == "live", 30, "the event stream")
        page.execute_script(WATCH)
        done = subprocess.run(["rosrun", "fsa_evolve", "run_fsa.py", str(REACH)], env=env, capture_output=True,
                              text=True, timeout=120, start_new_session=True)
        assert "succeeded after" in done.stdout, done.stdout + done.stderr
        wait_for(lambda: page.find_element("id", "run-outcome").text == "succeeded", 30, "the outcome on the page")
        trace = done.stdout.split("trace: ")[1].split()
        steps = [page.execute_script("return [arguments[0].dataset.state, arguments[0].dataset.outcome]", li)
                 for li in page.find_elements("css selector", "#steps li")]
        assert [f"{s}:{o}" for s, o in steps] == trace
        expected = [FSA.start]
        for item in trace:
            state, outcome = item.rsplit(":", 1)
            target = FSA[state].targets[outcome]
            expected.append(target if target in FSA else "@" + target)
        seen = page.execute_script("return window.seen")
        collapse = lambda values: [v for i, v in enumerate(values) if i == 0 or v != values[i - 1]]  # noqa: E731
        # "" before the run, then the start state and each step's target, in order, none skipped
        assert collapse(seen) == ["", *collapse(expected)], (seen, expected)
        assert page.find_element("css selector", "#fsa g.state.current").get_attribute("id") == "state:@succeeded"
        assert page.find_element("id", "run-fsa").text == str(REACH)
        # the blackboard the FSA ended with, as the executive's last status carries it, row for row
        said = subprocess.run(["rostopic", "echo", "-n", "1", "/executive/status/blackboard"], env=env,
                              capture_output=True, text=True, timeout=30, start_new_session=True).stdout
        board = json.loads(yaml.safe_load(said.split("\n---")[0]))
        rows = page.execute_script("return [...document.querySelectorAll('#board tbody tr')]"
                                   ".map((tr) => [tr.dataset.key, tr.cells[1].textContent])")
        assert board and [key for key, _ in rows] == sorted(board), (rows, board)
        assert all(json.loads(value) == board[key] for key, value in rows if not value.endswith("\u2026")), rows
        assert not page.find_element("id", "board-empty").is_displayed()
        # a second page opened now gets the whole run from its snapshot
        page.execute_script("window.open(arguments[0], 'second')", url)
        page.switch_to.window("second")
        wait_for(lambda: page.find_element("id", "run-outcome").text == "succeeded", 30, "the second page")
        assert len(page.find_elements("css selector", "#steps li")) == len(trace)
        assert not severe_errors(page)


# Records every state the drawing of each fsa: machine highlights, in order, by machine (the
# drawings are made again for each run: the observer watches the box that holds them).
WATCH_MACHINES = """
window.inner = {};
new MutationObserver((records) => {
  for (const r of records) {
    if (r.type !== 'attributes') continue;
    const skill = r.target.closest('.machine').dataset.skill;
    (window.inner[skill] = window.inner[skill] || []).push(r.target.dataset.current);
  }
}).observe(document.getElementById('machines'),
           {subtree: true, childList: true, attributes: true, attributeFilter: ['data-current']});
"""


@pytest.mark.ros
def test_the_page_draws_each_fsa_machine_and_follows_the_run_inside_it(tmp_path: Path) -> None:
    stack = ROOT / "config" / "fsa" / "stack.yaml"
    inner = load_fsa(ROOT / "config" / "fsa" / "move_to_grasp.yaml", get_task("move_to_grasp").all_skills.specs)
    with roscore(tmp_path / "ros") as env, \
            rosrun(env, tmp_path / "skills.log", "skill_server.py", "_task:=stack", "_seed:=2"), \
            rosrun(env, tmp_path / "executive.log", "executive.py"), \
            rosrun(env, tmp_path / "viewer.log", "viewer.py", "_port:=0") as viewer, chromium() as page:
        page.get(param_when_set(env, "/viewer/url", viewer, tmp_path / "viewer.log"))
        wait_for(lambda: page.find_element("id", "connection").text == "live", 30, "the event stream")
        done = subprocess.run(["rosrun", "fsa_evolve", "run_fsa.py", str(stack)], env=env, capture_output=True,
                              text=True, timeout=120, start_new_session=True)
        assert "after" in done.stdout, done.stdout + done.stderr
        wait_for(lambda: page.find_element("id", "run-outcome").text != "", 30, "the outcome on the page")
        boxes = page.find_elements("css selector", "#machines .machine")
        assert [b.get_attribute("data-skill") for b in boxes] == ["fsa:move_to_grasp.yaml"]
        drawn = {e.get_attribute("id") for e in boxes[0].find_elements("css selector", "g.node")}
        assert drawn >= {f"state:{s.name}" for s in inner.states}
        # a second run, watched from its start: the machine's drawing follows the states inside it
        page.refresh()
        wait_for(lambda: page.find_elements("css selector", "#machines .machine"), 30, "the machines again")
        page.execute_script(WATCH_MACHINES)
        again = subprocess.run(["rosrun", "fsa_evolve", "run_fsa.py", str(stack)], env=env, capture_output=True,
                               text=True, timeout=120, start_new_session=True)
        assert "after" in again.stdout, again.stdout + again.stderr
        wait_for(lambda: page.find_element("id", "run-number").text == "2", 30, "the second run")
        wait_for(lambda: page.find_element("id", "run-outcome").text != "", 30, "its outcome")
        seen = page.execute_script("return window.inner")["fsa:move_to_grasp.yaml"]
        names = {s.name for s in inner.states}
        assert {v for v in seen if v} and {v for v in seen if v} <= names, seen
        assert seen[-1] == "", seen  # nothing inside is highlighted once the run has ended
        assert not severe_errors(page)


# Records, each time the best-fitness line is redrawn, its number of points and the generation shown.
WATCH_PLOT = """
const line = document.querySelector('#plot polyline.best');
window.points = [];
new MutationObserver(() => {
  const text = line.getAttribute('points').trim();
  const shown = /^generation (\\d+) of/.exec(document.getElementById('evo-line').textContent);
  window.points.push([text ? text.split(' ').length : 0, shown ? Number(shown[1]) : -1]);
}).observe(line, {attributes: true, attributeFilter: ['points']});
"""


@pytest.mark.ros
def test_the_page_plots_an_evolution_a_point_per_generation_and_draws_its_champion(tmp_path: Path) -> None:
    with roscore(tmp_path / "ros") as env, \
            rosrun(env, tmp_path / "viewer.log", "viewer.py", "_port:=0") as viewer, chromium() as page:
        page.get(param_when_set(env, "/viewer/url", viewer, tmp_path / "viewer.log"))
        wait_for(lambda: page.find_element("id", "connection").text == "live", 30, "the event stream")
        page.execute_script(WATCH_PLOT)
        out = tmp_path / "run"
        done = subprocess.run([sys.executable, "-m", "fsa_evolve", "evolve", "--ros", "--task", "reach", "--seed", "3",
                               "--generations", "8", "--population", "40", "--trials", "5", "--out", str(out)],
                              env=env, capture_output=True, text=True, timeout=300, start_new_session=True)
        assert done.returncode == 0, done.stderr[-3000:]
        generations = len((out / "stats.jsonl").read_text().splitlines())
        wait_for(lambda: "finished" in page.find_element("id", "evo-line").text, 30, "the end of the evolution")
        points = page.execute_script("return window.points")
        # The curve holds a point per generation shown, all along (a late page gets the whole curve
        # at once; messages sent before the page's subscription connected are not needed)
        assert all(count == shown for count, shown in points), points
        counts = sorted({count for count, _ in points})
        assert counts == list(range(counts[0], generations + 1)) and len(counts) >= 3, points
        line = page.find_element("id", "evo-line").text
        assert line.startswith(f"generation {generations} of 8:") and "per second" in line, line
        champion = page.find_elements("css selector", "#champion g.state")
        best = load_fsa(out / "best.yaml", SPECS)
        assert {g.get_attribute("id") for g in champion} == \
            {f"state:{s.name}" for s in best.states} | {f"state:@{o}" for o in best.outcomes}
        assert page.find_element("id", "evo-task").text == "reach" and not severe_errors(page)
        # beside the noisy fitness, the champion the run returned on its held-out scenarios
        held = json.loads((out / "summary.json").read_text())["holdout"]
        low, high = (100 * v for v in held["success_rate_ci95"])
        assert page.find_element("id", "evo-holdout").text == (
            f"champion on 100 held-out scenarios (generation {generations}): {100 * held['success_rate']:.1f} % "
            f"success (95 % CI {low:.1f} % to {high:.1f} %), {held['successes']} of 100")


@pytest.mark.ros
def test_the_page_shows_why_a_run_was_aborted_and_switches_to_the_next_run(tmp_path: Path) -> None:
    with roscore(tmp_path / "ros") as env, \
            rosrun(env, tmp_path / "skills.log", "skill_server.py", "_task:=reach", "_seed:=2", "_delay:=3"), \
            rosrun(env, tmp_path / "executive.log", "executive.py", "_skill_timeout:=0.5"), \
            rosrun(env, tmp_path / "viewer.log", "viewer.py", "_port:=0") as viewer, chromium() as page:
        page.get(param_when_set(env, "/viewer/url", viewer, tmp_path / "viewer.log"))
        wait_for(lambda: page.find_element("id", "connection").text == "live", 30, "the event stream")
        for number in (1, 2):
            done = subprocess.run(["rosrun", "fsa_evolve", "run_fsa.py", str(REACH)], env=env, capture_output=True,
                                  text=True, timeout=120, start_new_session=True)
            assert done.returncode == 2 and "aborted after 0 step(s)" in done.stderr, done.stdout + done.stderr
            wait_for(lambda: page.find_element("id", "run-number").text == str(number)
                     and page.find_element("id", "run-outcome").text == "aborted", 30, f"run {number} aborted")
            assert page.find_element("id", "run-reason").text == \
                f"skill '{FSA[FSA.start].skill}' did not finish within 0.5 s (its server may have died)"
            assert page.find_elements("css selector", "#steps li") == []
            # the highlight stays where the run stopped: it ended in no outcome of the FSA's own
            assert page.find_element("css selector", "#fsa g.state.current").get_attribute("id") == f"state:{FSA.start}"


@pytest.mark.ros
def test_a_run_whose_executive_dies_is_shown_stopped_not_live(tmp_path: Path) -> None:
    with roscore(tmp_path / "ros") as env, \
            rosrun(env, tmp_path / "skills.log", "skill_server.py", "_task:=reach", "_seed:=2", "_delay:=2"), \
            rosrun(env, tmp_path / "executive.log", "executive.py") as executive, \
            rosrun(env, tmp_path / "viewer.log", "viewer.py", "_port:=0") as viewer, chromium() as page:
        page.get(param_when_set(env, "/viewer/url", viewer, tmp_path / "viewer.log"))
        wait_for(lambda: page.find_element("id", "connection").text == "live", 30, "the event stream")
        with open(tmp_path / "run_fsa.log", "w") as out:
            client = subprocess.Popen(["rosrun", "fsa_evolve", "run_fsa.py", str(REACH), "--wait", "60"], env=env,
                                      stdout=out, stderr=subprocess.STDOUT, start_new_session=True)
        try:
            wait_for(lambda: page.find_element("id", "run-state").text.startswith("step 1: "), 60, "the run on the page")
            os.killpg(executive.pid, signal.SIGKILL)  # as a crash would: nothing unregistered, no last status
            wait_for(lambda: page.find_element("id", "run-outcome").text == "unknown", 30, "the run shown stopped")
            assert page.find_element("id", "run-reason").text == \
                "no word from /executive: the executive stopped before the run ended"
            assert page.find_element("id", "run-state").text.startswith("stopped after 0 step(s)")
            assert not severe_errors(page)
        finally:
            stop_group(client)


@pytest.mark.ros
def test_after_a_roscore_restart_the_viewer_registers_again_and_follows_the_next_run(tmp_path: Path) -> None:
    cores: list = []
    with roscore(tmp_path / "ros", handle=cores) as env, \
            rosrun(env, tmp_path / "viewer.log", "viewer.py", "_port:=0") as viewer:
        url = param_when_set(env, "/viewer/url", viewer, tmp_path / "viewer.log")
        cores[0].kill()
        cores[0].start()
        # its ~url is back on the new master
        assert param_when_set(env, "/viewer/url", viewer, tmp_path / "viewer.log") == url
        master = xmlrpc.client.ServerProxy(env["ROS_MASTER_URI"])
        wait_for(lambda: master.lookupNode("/test", "/viewer")[0] == 1, 30, "the viewer in the new master")
        with rosrun(env, tmp_path / "skills.log", "skill_server.py", "_task:=reach", "_seed:=2"), \
                rosrun(env, tmp_path / "executive.log", "executive.py"):
            done = subprocess.run(["rosrun", "fsa_evolve", "run_fsa.py", str(REACH)], env=env, capture_output=True,
                                  text=True, timeout=120, start_new_session=True)
            assert "succeeded after" in done.stdout, done.stdout + done.stderr

            def state() -> dict:
                host, port = url.split("//")[1].strip("/").split(":")
                page = http.client.HTTPConnection(host, int(port), timeout=10)
                try:
                    page.request("GET", "/state")
                    return json.loads(page.getresponse().read())
                finally:
                    page.close()

            wait_for(lambda: (state()["run"] or {}).get("outcome") == "succeeded", 30, "the run's end in the viewer")


@pytest.mark.ros
def test_viewer_true_on_a_launch_file_starts_the_viewer_beside_the_executive(tmp_path: Path) -> None:
    with roscore(tmp_path / "ros") as env:
        log = tmp_path / "launch.log"
        with open(log, "w") as out:
            launch = subprocess.Popen(["roslaunch", "fsa_evolve", "robot.launch", "viewer:=true", "viewer_port:=0"],
                                      env=env, stdout=out, stderr=subprocess.STDOUT, start_new_session=True)
        try:
            url = param_when_set(env, "/viewer/url", launch, log)
            host, port = url.split("//")[1].strip("/").split(":")
            page = http.client.HTTPConnection(host, int(port), timeout=10)
            page.request("GET", "/state")
            assert json.loads(page.getresponse().read()) == {"run": None, "evolution": None}
            page.close()
        finally:
            stop_group(launch)
        assert "viewer: serving " + url in log.read_text()


@pytest.mark.ros
@pytest.mark.parametrize("port, message", [
    ("99999", "viewer: error: /viewer/port: 99999 is not a port (0 to 65535; 0 takes a free one)"),
    ("'http'", "viewer: error: /viewer/port: 'http' is not a port (0 to 65535; 0 takes a free one)"),
])
def test_a_bad_port_is_a_one_line_error_and_status_2(tmp_path: Path, port: str, message: str) -> None:
    with roscore(tmp_path / "ros") as env:
        done = subprocess.run(["rosrun", "fsa_evolve", "viewer.py", f"_port:={port}"], env=env, capture_output=True,
                              text=True, timeout=60, start_new_session=True)
    assert done.returncode == 2 and done.stderr.strip() == message, (done.returncode, done.stderr)


def test_a_port_in_use_is_a_one_line_error() -> None:
    taken = LiveServer(LiveView(), port=0)
    try:
        with pytest.raises(FsaEvolveError, match=r"^viewer: cannot serve on 127\.0\.0\.1:\d+: Address already in use$"):
            LiveServer(LiveView(), port=taken.server_address[1])
    finally:
        taken.server_close()
