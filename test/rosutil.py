"""A real roscore for tests: on a free port, in its own process group, always killed."""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import time
import xmlrpc.client
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def stop_group(proc: subprocess.Popen, timeout: float = 10) -> None:
    """SIGINT the process group (ROS shuts down cleanly on it), then SIGKILL what is left."""
    if proc.poll() is None:
        for sig, wait in ((signal.SIGINT, timeout), (signal.SIGKILL, timeout)):
            try:
                os.killpg(proc.pid, sig)
            except ProcessLookupError:
                break
            try:
                proc.wait(timeout=wait)
                break
            except subprocess.TimeoutExpired:
                continue
    try:
        os.killpg(proc.pid, signal.SIGKILL)  # children that outlived their leader
    except ProcessLookupError:
        pass


def master_is_up(uri: str) -> bool:
    proxy = xmlrpc.client.ServerProxy(uri)
    old = socket.getdefaulttimeout()
    socket.setdefaulttimeout(1.0)
    try:
        code, _, _ = proxy.getSystemState("/fsa_evolve_test")
        return code == 1
    except (OSError, xmlrpc.client.Error):
        return False
    finally:
        socket.setdefaulttimeout(old)


@contextmanager
def roscore(home: Path, timeout: float = 30) -> Iterator[dict[str, str]]:
    """Start ``roscore`` on a free port; yield the environment that points nodes at it."""
    if shutil.which("roscore") is None:
        raise RuntimeError("roscore is not installed: run the tests through 'make test'")
    port = free_port()
    env = {**os.environ, "ROS_MASTER_URI": f"http://127.0.0.1:{port}", "ROS_IP": "127.0.0.1",
           "ROS_HOME": str(home), "ROS_LOG_DIR": str(home / "log")}
    env.pop("ROS_HOSTNAME", None)
    proc = subprocess.Popen(["roscore", "-p", str(port)], env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.monotonic() + timeout
        while not master_is_up(env["ROS_MASTER_URI"]):
            if proc.poll() is not None:
                raise RuntimeError(f"roscore exited with status {proc.returncode}")
            if time.monotonic() > deadline:
                raise RuntimeError(f"roscore did not answer on port {port} within {timeout} s")
            time.sleep(0.1)
        yield env
    finally:
        stop_group(proc)
