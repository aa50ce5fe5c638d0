"""Goals to an action server, followed by polling their handles.

``actionlib.SimpleActionClient`` learns of its goal only once ``send_goal`` has returned, so a
server that answers at once (a skill that fails before moving anything, an executive that
refuses a file) can finish the goal before the client tracks it: the client then drops the
transitions ("Got a transition callback on a goal handle that we're not tracking") and waits
for a result that never comes. A plain ``actionlib.ActionClient`` registers the goal's handle
before the goal leaves, and ``GoalClient`` polls that handle. It also notices a server that
stopped answering: an action server publishes its goals' status several times a second, and
a server that has been silent for ``silence`` seconds while a goal was under way has died or
hangs (a killed server leaves no status and no result, so the handle alone would wait forever).

Every action client of the ROS layer is a ``GoalClient``: the executive's skill calls,
``run_fsa.py``, the validation driver, the robot's ``move_base``.
"""

from __future__ import annotations

import threading
import time
from typing import Any, Callable

import actionlib
import rospy
from actionlib_msgs.msg import GoalStatus, GoalStatusArray

POLL = 0.002  # seconds between two looks at a goal's handle
SILENCE = 5.0  # seconds without a status message after which a server counts as gone

ENDED, TIMEOUT, STOPPED, SILENT, SHUTDOWN = "ended", "timeout", "stopped", "silent", "shutdown"


def ended(handle: Any) -> bool:
    """Whether a goal's handle has its result (or its server lost the goal)."""
    return handle.get_comm_state() in (actionlib.CommState.DONE, actionlib.CommState.LOST)


class GoalClient:
    """A plain ``ActionClient`` for the action ``name`` of type ``action``, its goals polled.

    ``silence``: seconds without a status message from the server, while a goal is under way,
    after which ``wait`` gives up with ``SILENT``; None never gives up on that account."""

    def __init__(self, name: str, action: Any, silence: float | None = SILENCE) -> None:
        self.name = name
        self.silence = silence
        self.client = actionlib.ActionClient(name, action)
        self._lock = threading.Lock()
        self._heard = time.monotonic()
        self._status = rospy.Subscriber(rospy.remap_name(name) + "/status", GoalStatusArray, self._on_status,
                                        queue_size=1)

    def _on_status(self, _msg: GoalStatusArray) -> None:
        with self._lock:
            self._heard = time.monotonic()

    def silent_for(self) -> float:
        """Seconds since the server's last status message."""
        with self._lock:
            return time.monotonic() - self._heard

    def wait_for_server(self, timeout: float) -> bool:
        """Whether the server is connected within ``timeout`` seconds."""
        return bool(self.client.wait_for_server(rospy.Duration(timeout)))

    def send(self, goal: Any, feedback: Callable[[Any], None] | None = None) -> Any:
        """The handle of ``goal``, sent now; ``feedback(msg)`` is called with each feedback."""
        with self._lock:
            self._heard = time.monotonic()  # the silence counts from here
        return self.client.send_goal(goal, feedback_cb=(lambda _h, fb: feedback(fb)) if feedback else None)

    def wait(self, handle: Any, timeout: float | None = None, stop: Callable[[], bool] = lambda: False) -> str:
        """How the wait for ``handle``'s end ended: ``ENDED``; ``TIMEOUT`` after ``timeout``
        seconds (None: no limit); ``STOPPED`` when ``stop()`` said so; ``SILENT`` when the server
        went silent; ``SHUTDOWN`` when this node is shutting down. Nothing is cancelled here."""
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            if ended(handle):
                return ENDED
            if stop():
                return STOPPED
            if deadline is not None and time.monotonic() > deadline:
                return TIMEOUT
            if self.silence is not None and self.silent_for() > self.silence:
                return SILENT
            if rospy.is_shutdown():
                return SHUTDOWN
            time.sleep(POLL)

    def cancel(self, handle: Any, timeout: float = 2.0) -> bool:
        """Cancel ``handle``'s goal and wait up to ``timeout`` seconds for its end; whether it ended."""
        handle.cancel()
        deadline = time.monotonic() + timeout
        while not ended(handle) and time.monotonic() < deadline and not rospy.is_shutdown():
            time.sleep(POLL)
        return ended(handle)

    @staticmethod
    def outcome(handle: Any) -> tuple[int, Any]:
        """(terminal ``GoalStatus`` state, result or None) of an ended goal; LOST when its
        server lost it."""
        if handle.get_comm_state() == actionlib.CommState.LOST:
            return GoalStatus.LOST, None
        return handle.get_terminal_state(), handle.get_result()

    def close(self) -> None:
        self._status.unregister()
        self.client.stop()
