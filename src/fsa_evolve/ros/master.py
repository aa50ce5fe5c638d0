"""Surviving a roscore restart: register a node's topics and services again with the new master.

rospy registers a node's publications, subscriptions and services once, when the node
starts. A roscore that is restarted comes back empty: connections already made keep
working peer to peer, but no node that starts later can find the old ones, and the
parameters are gone. ``MasterWatch`` asks the master for its pid every ``period`` seconds;
when the pid differs from the one the node registered with, it registers everything again
through the master API, as rospy did at start, hands each subscription's publishers to the
node's own slave API (``publisherUpdate``, which connects to the new ones and keeps the live
ones), and calls ``on_restart`` so the node can put back the parameters it owns.

The pid to compare with is taken by ``master_pid()`` *before* the node registers or sets
anything: a master restarted while the node is setting up (rospy's registrations wait for
the new one) then still counts as a restart, and the parameters set on the old master are
put back.
"""

from __future__ import annotations

import http.client
import threading
import xmlrpc.client
from typing import Any, Callable

import rosgraph
import rospy
from rospy.impl.registration import get_service_manager, get_topic_manager


class _Timeout(xmlrpc.client.Transport):
    """An XML-RPC transport whose calls give up after ``seconds`` (a dead master must not hang us)."""

    def __init__(self, seconds: float) -> None:
        super().__init__()
        self.seconds = seconds

    def make_connection(self, host: Any) -> Any:
        connection = super().make_connection(host)
        connection.timeout = self.seconds
        return connection


def _proxy(uri: str, timeout: float) -> xmlrpc.client.ServerProxy:
    return xmlrpc.client.ServerProxy(uri, transport=_Timeout(timeout), allow_none=True)


# What a call to a master that is going or not yet ready raises (set_param: ROSException).
_UNREACHABLE = (OSError, http.client.HTTPException, xmlrpc.client.Error, rospy.ROSException)


def master_pid(timeout: float = 2.0) -> int | None:
    """The pid of the master this node talks to; None when it does not answer within ``timeout`` s."""
    try:
        code, _, pid = _proxy(rosgraph.get_master_uri(), timeout).getPid(rospy.get_caller_id())
    except _UNREACHABLE:
        return None
    return int(pid) if code == 1 else None


class MasterWatch:
    """Watch the master from a daemon thread of an initialised node (see the module docstring).

    ``since`` is the master's pid from ``master_pid()`` taken before the node registered its
    topics and services and set its parameters (None: not known, any master counts as new).
    """

    def __init__(self, since: int | None, on_restart: Callable[[], None] | None = None, *, period: float = 1.0,
                 timeout: float = 2.0) -> None:
        self.on_restart = on_restart
        self.period = period
        self.timeout = timeout
        self.pid = since
        self._stop = threading.Event()
        rospy.on_shutdown(self._stop.set)
        self._thread = threading.Thread(target=self._loop, name="master_watch", daemon=True)
        self._thread.start()

    def _loop(self) -> None:
        while not self._stop.wait(self.period):
            pid = master_pid(self.timeout)
            if pid is None or pid == self.pid:
                continue
            try:
                self.register_again()
                if self.on_restart is not None:
                    self.on_restart()
            except _UNREACHABLE as exc:  # the master went away again, or was not ready: next round
                rospy.logwarn("master watch: registering again failed (%s); will retry", exc)
                continue
            self.pid = pid
            rospy.logwarn("master watch: the ROS master restarted (pid %s); registered again", pid)

    def register_again(self) -> None:
        caller, uri = rospy.get_caller_id(), rospy.get_node_uri()
        master, node = _proxy(rosgraph.get_master_uri(), self.timeout), _proxy(uri, self.timeout)
        for name, data_type in get_topic_manager().get_publications():
            master.registerPublisher(caller, name, data_type, uri)
        for name, data_type in get_topic_manager().get_subscriptions():
            code, _, publishers = master.registerSubscriber(caller, name, data_type, uri)
            if code == 1:
                node.publisherUpdate("/master", name, publishers)
        for name, service_uri in get_service_manager().get_services():
            master.registerService(caller, name, service_uri, uri)


def live_publishers(topic: str, timeout: float = 1.0) -> list[str] | None:
    """The nodes registered as publishing ``topic`` whose process is there: a node killed by
    SIGKILL stays registered with the master until someone asks it, and its port refuses the
    ping. A node that does not answer within ``timeout`` seconds counts as there (busy: a long
    computation may hold its interpreter). None when the master does not answer."""
    caller = rospy.get_caller_id()
    master = _proxy(rosgraph.get_master_uri(), timeout)
    try:
        code, _, (publishers, _, _) = master.getSystemState(caller)
    except (OSError, xmlrpc.client.Error):
        return None
    if code != 1:
        return None
    alive = []
    for name in next((nodes for t, nodes in publishers if t == topic), []):
        try:
            code, _, uri = master.lookupNode(caller, name)
            if code != 1:
                continue
            _proxy(uri, timeout).getPid(caller)
        except ConnectionRefusedError:  # nothing listens on the node's port: its process is gone
            continue
        except (OSError, xmlrpc.client.Error):  # slow or busy, not gone
            pass
        alive.append(name)
    return alive
