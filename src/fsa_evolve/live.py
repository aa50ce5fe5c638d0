"""The live view: what a browser page shows of a running FSA and of an evolution, and the
small web server that streams it.

``LiveView`` holds the picture (the FSA being run, drawn by Graphviz with an id on every
state and arrow; the steps so far; the run's outcome; an evolution's per-generation
statistics and champion) and turns every change into an event. ``LiveServer`` serves the
page (``/``, its script and style, all from this package: nothing from the internet), a
JSON snapshot (``/state``) and the events as server-sent events (``/events``): a page gets
the snapshot when it connects and then each event as it happens, so it never polls and never
reloads, and any number of pages can watch at once. A page that falls behind by more than
``QUEUE`` events is dropped; its browser reconnects and starts again from a snapshot.

This module knows nothing of ROS: ``fsa_evolve.ros.viewer`` feeds it from the executive's
and the evolution's topics, and anything else can feed it the same way.
"""

from __future__ import annotations

import collections
import json
import queue
import threading
from dataclasses import dataclass
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from typing import Any, Callable, Mapping

from fsa_evolve.draw import describe_params, edge_id, svg_text, to_dot
from fsa_evolve.errors import FsaEvolveError
from fsa_evolve.fsa import SkillFsa
from fsa_evolve.skills import SkillSpec

RECENT = 500         # steps and statuses kept to replay onto a run whose structure came late
WEB = Path(__file__).with_name("web")  # the page's files (package data)
QUEUE = 1000          # events a page may lag behind before it is dropped
KEEPALIVE = 15.0      # seconds between comments on an idle stream (proxies close silent ones)
STEPS_KEPT = 2000     # steps of a run kept for pages that connect late
_FILES = {"/": ("index.html", "text/html; charset=utf-8"),
          "/viewer.js": ("viewer.js", "text/javascript; charset=utf-8"),
          "/viewer.css": ("viewer.css", "text/css; charset=utf-8")}


def drawing(fsa: SkillFsa, specs: Mapping[str, SkillSpec]) -> dict[str, Any]:
    """The FSA as the page draws it: the SVG (ids from ``draw.node_id``/``edge_id``) and, per
    state, its skill and parameters in the skill's units."""
    return {
        "svg": svg_text(to_dot(fsa, specs, ids=True)),
        "start": fsa.start,
        "outcomes": list(fsa.outcomes),
        "states": {s.name: {"skill": s.skill, "params": describe_params(s.params, specs.get(s.skill), limit=40)}
                   for s in fsa.states},
    }


def arrow(state: str, to: str, states: Mapping[str, Any]) -> str:
    """The id of the arrow a step from ``state`` to ``to`` (a state or a machine outcome) takes."""
    return edge_id(state, to if to in states else "@" + to)


@dataclass
class _Subscriber:
    events: "queue.Queue[tuple[str, Any] | None]"
    dropped: bool = False


class LiveView:
    """The state of the page, changed by the feeding side, streamed to every page."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._subscribers: list[_Subscriber] = []
        self.run: dict[str, Any] | None = None
        self.evolution: dict[str, Any] | None = None
        self.runs = 0  # runs started since the view began
        # Structure, status and steps come on separate streams: a run's first steps may come
        # before its structure. Every item carries its stamp (one clock: the executive's); a
        # new run takes the items stamped at or after its own stamp, and the highlight moves
        # only forward in time.
        self._recent: collections.deque[tuple[float, str, dict[str, Any]]] = collections.deque(maxlen=RECENT)
        self._moved = float("-inf")
        self._board_at = float("-inf")  # the stamp of the blackboard shown: it too only moves forward

    # --- the feeding side ---

    def start_run(self, source: str, fsa: SkillFsa, specs: Mapping[str, SkillSpec], *, stamp: float,
                  machines: Mapping[str, tuple[str, SkillFsa]] | None = None) -> None:
        """A run of ``fsa`` (from ``source``), published at ``stamp``, begins: the pages switch to
        it. ``machines``: for each ``fsa:`` skill its states call at any depth, (file, FSA), each
        drawn beside it."""
        picture = drawing(fsa, specs)
        subs = {skill: {"fsa": file, **drawing(sub, specs)} for skill, (file, sub) in (machines or {}).items()}
        with self._lock:
            self.runs += 1
            self.run = {"number": self.runs, "fsa": source, **picture, "machines": subs, "current": fsa.start,
                        "steps": [], "running": True, "outcome": "", "reason": "", "state": "", "skill": "",
                        "step": 0, "elapsed": 0.0, "since": stamp, "blackboard": {}}
            self._moved = self._board_at = stamp
            early = [(kind, item) for t, kind, item in self._recent if t >= stamp]
            for kind, item in early:  # applied before the pages hear of the run: it arrives whole
                (self._step if kind == "step" else self._status)(item, emit=False)
            self._emit("run", self.run)

    def status(self, *, state: str, skill: str, step: int, elapsed: float, running: bool, stamp: float,
               outcome: str = "", reason: str = "", blackboard: Mapping[str, Any] | None = None) -> None:
        """The executive's status: the state it is in (``a/b/c`` inside fsa: states), or the end;
        ``blackboard`` what the skills share as it is entered (or at the end)."""
        item = {"state": state, "skill": skill, "step": step, "elapsed": elapsed, "running": running,
                "outcome": outcome, "reason": reason, "stamp": stamp, "blackboard": blackboard}
        with self._lock:
            self._recent.append((stamp, "status", item))
            if self.run is not None and stamp >= self.run["since"]:
                self._status(item)

    def stepped(self, *, path: list[str], state: str, outcome: str, to: str, step: int, stamp: float,
                blackboard: Mapping[str, Any] | None = None) -> None:
        """One step at any depth (``blackboard``: as its skill left it); a top-level step also
        moves the highlight along its arrow."""
        item = {"path": list(path), "state": state, "outcome": outcome, "to": to, "step": step, "stamp": stamp,
                "blackboard": blackboard}
        with self._lock:
            self._recent.append((stamp, "step", item))
            if self.run is not None and stamp >= self.run["since"]:
                self._step(item)

    def _status(self, item: dict[str, Any], emit: bool = True) -> None:
        run = self.run
        assert run is not None
        change = dict(item)
        top = item["state"].split("/", 1)[0]
        if not item["running"] and item["outcome"] in run["outcomes"]:
            top = "@" + item["outcome"]
        if top and item["stamp"] >= self._moved:
            run["current"], self._moved = top, item["stamp"]
        change["current"] = run["current"]
        change["blackboard"] = self._board(item)
        run.update(change)
        if emit:
            self._emit("status", change)

    def _board(self, item: dict[str, Any]) -> dict[str, Any]:
        """The run's blackboard after ``item``: its own if it carries one no older than the one shown."""
        run = self.run
        assert run is not None
        if item["blackboard"] is not None and item["stamp"] >= self._board_at:
            run["blackboard"], self._board_at = dict(item["blackboard"]), item["stamp"]
        return run["blackboard"]

    def _step(self, item: dict[str, Any], emit: bool = True) -> None:
        run = self.run
        assert run is not None
        entry = dict(item)
        if not item["path"]:
            entry["edge"] = arrow(item["state"], item["to"], run["states"])
            if item["stamp"] >= self._moved:
                run["current"] = item["to"] if item["to"] in run["states"] else "@" + item["to"]
                self._moved = item["stamp"]
        entry["current"] = run["current"]
        entry["blackboard"] = self._board(item)
        run["steps"].append(entry)
        del run["steps"][:-STEPS_KEPT]
        if emit:
            self._emit("step", entry)

    def evolution_status(self, status: Mapping[str, Any], champion: tuple[SkillFsa, Mapping[str, SkillSpec]] | None
                         ) -> None:
        """One generation of an evolution (``status``: task, seed, generation, generations,
        evaluations, best, mean, best_so_far, best_success_rate, states, elapsed,
        evaluations_per_second, seconds_left, finished, stop_reason, holdout (the champion on the
        run's held-out scenarios: generation, trials, successes, success_rate, ci95; or None);
        optionally history, every generation's (best, mean) from generation 0); ``champion`` the
        best FSA so far to draw."""
        with self._lock:
            fresh = (self.evolution is None or status["generation"] < self.evolution["generation"]
                     or (status["task"], status["seed"]) != (self.evolution["task"], self.evolution["seed"]))
            if fresh:
                self.evolution = {"points": [], "champion": None}
            status = dict(status)
            history = status.pop("history", None)
            if history:  # the whole curve so far: a view that started late draws it all
                self.evolution["points"] = [{"generation": g, "best": b, "mean": m} for g, (b, m) in enumerate(history)]
            else:
                point = {"generation": status["generation"], "best": status["best"], "mean": status["mean"]}
                self.evolution["points"] = [p for p in self.evolution["points"]
                                            if p["generation"] < status["generation"]] + [point]
            self.evolution.update(status)
            self.evolution.pop("lost", None)
            if champion is not None:
                self.evolution["champion"] = drawing(*champion)
            self._emit("evolution", {**self.evolution, "fresh": fresh})

    def lost(self, *, run: str | None = None, evolution: str | None = None) -> None:
        """A feed is cut (its publisher is gone): a run still shown running ends with the reason
        ``run``, an evolution not finished is marked with ``evolution``. Neither stays "live"."""
        with self._lock:
            if run is not None and self.run is not None and self.run["running"]:
                change = {"running": False, "outcome": "", "reason": run, "current": self.run["current"]}
                self.run.update(change)
                self._emit("status", change)
            if evolution is not None and self.evolution is not None and not self.evolution.get("finished") \
                    and self.evolution.get("lost") != evolution:
                self.evolution["lost"] = evolution
                self._emit("evolution", {**self.evolution, "fresh": False})

    # --- the page side ---

    def snapshot(self) -> str:
        """Everything the page shows now, as JSON text (taken under the lock: the feeding side
        changes these dictionaries in its own threads)."""
        with self._lock:
            return self._snapshot()

    def _snapshot(self) -> str:
        return json.dumps({"run": self.run, "evolution": self.evolution})

    def subscribe(self) -> tuple[_Subscriber, str]:
        """A new page's stream and the snapshot it starts from (no event is lost in between)."""
        with self._lock:
            sub = _Subscriber(queue.Queue(QUEUE))
            self._subscribers.append(sub)
            return sub, self._snapshot()

    def unsubscribe(self, sub: _Subscriber) -> None:
        with self._lock:
            if sub in self._subscribers:
                self._subscribers.remove(sub)

    def close(self) -> None:
        """End every stream (the server is stopping)."""
        with self._lock:
            for sub in self._subscribers:
                sub.dropped = True
                try:
                    sub.events.put_nowait(None)
                except queue.Full:
                    pass
            self._subscribers.clear()

    def _emit(self, kind: str, data: Any) -> None:
        text = json.dumps(data)
        for sub in list(self._subscribers):
            try:
                sub.events.put_nowait((kind, text))
            except queue.Full:  # a page that stopped reading: it reconnects from a snapshot
                sub.dropped = True
                self._subscribers.remove(sub)

    @property
    def pages(self) -> int:
        """Pages connected now."""
        with self._lock:
            return len(self._subscribers)


def _static(name: str) -> bytes:
    return (WEB / name).read_bytes()


class _Handler(BaseHTTPRequestHandler):
    server: "LiveServer"
    protocol_version = "HTTP/1.1"

    def log_message(self, format: str, *args: Any) -> None:  # noqa: A002 (the base class's name)
        self.server.log(f"{self.address_string()} {format % args}")

    def do_GET(self) -> None:  # noqa: N802 (the base class's name)
        path = self.path.split("?", 1)[0]
        if path in _FILES:
            name, kind = _FILES[path]
            self._send(HTTPStatus.OK, kind, _static(name))
        elif path == "/state":
            self._send(HTTPStatus.OK, "application/json", self.server.view.snapshot().encode())
        elif path == "/events":
            self._events()
        else:
            self._send(HTTPStatus.NOT_FOUND, "text/plain; charset=utf-8", f"no page {path}\n".encode())

    def _send(self, status: HTTPStatus, kind: str, body: bytes) -> None:
        self.send_response(status)
        self.send_header("Content-Type", kind)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.end_headers()
        self.wfile.write(body)

    def _events(self) -> None:
        view = self.server.view
        sub, snapshot = view.subscribe()
        try:
            self.send_response(HTTPStatus.OK)
            self.send_header("Content-Type", "text/event-stream")
            self.send_header("Cache-Control", "no-store")
            self.send_header("Connection", "close")
            self.end_headers()
            self.close_connection = True
            self._event("snapshot", snapshot)
            while not sub.dropped:
                try:
                    item = sub.events.get(timeout=KEEPALIVE)
                except queue.Empty:
                    self.wfile.write(b": idle\n\n")
                    self.wfile.flush()
                    continue
                if item is None:
                    break
                self._event(*item)
        except (BrokenPipeError, ConnectionResetError):
            pass  # the page went away
        finally:
            view.unsubscribe(sub)

    def _event(self, kind: str, text: str) -> None:
        self.wfile.write(f"event: {kind}\ndata: {text}\n\n".encode())
        self.wfile.flush()


class LiveServer(ThreadingHTTPServer):
    """The page on ``http://host:port/`` for ``view``; ``port`` 0 takes a free one."""

    daemon_threads = True

    def __init__(self, view: LiveView, host: str = "127.0.0.1", port: int = 0,
                 log: Callable[[str], None] = lambda line: None) -> None:
        try:
            super().__init__((host, port), _Handler)
        except OSError as exc:
            raise FsaEvolveError(f"viewer: cannot serve on {host}:{port}: {exc.strerror or exc}") from None
        self.view = view
        self.log = log
        self._thread: threading.Thread | None = None

    @property
    def url(self) -> str:
        host, port = self.server_address[:2]
        return f"http://{host}:{port}/"

    def start(self) -> "LiveServer":
        self._thread = threading.Thread(target=self.serve_forever, name="viewer-http", daemon=True)
        self._thread.start()
        return self

    def stop(self) -> None:
        self.view.close()
        self.shutdown()
        self.server_close()
        if self._thread is not None:
            self._thread.join(timeout=5)
