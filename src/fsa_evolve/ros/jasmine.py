"""The Jasmine bridge node: a serial base station (``fsa_evolve.swarm.wire``) to ROS topics.

Per robot N: ``/jasmine/N/sensors`` (JasmineSensors), ``/jasmine/N/fitness`` (JasmineFitness),
``/jasmine/N/phenome`` (JasminePhenome, latched); ``~upload`` (UploadPhenome) installs a
phenome on a robot (the paper's copy of an evolved solution to the real robots); ``~status``
(JasmineBridgeStatus) says whether the line is up and how many frames were dropped. With
``~record_dir`` each robot's sensor rows are appended to ``robot-N.csv`` there, the input of
``fsa-evolve phenome run --sensors`` and of simulations fed with real sensor data. With
``~shadow`` (a phenome file) the bridge runs that automaton on every robot's live sensor
stream and publishes ``/jasmine/N/shadow`` (JasmineShadow: its state, the instruction it would
perform, the fitness it would score): the paper's proposal of feeding real sensor data into
the evaluation of automata in simulation (open loop: the real robot's own automaton moves it).

Parameters: ``~port`` (required), ``~baud`` (115200), ``~reconnect_period`` (1 s),
``~upload_timeout`` (10 s: the most an upload may take, retransmissions included),
``~upload_first_wait`` (0.1 s) and ``~upload_max_wait`` (0.5 s: the wait for a robot's status,
doubling after each silence), ``~status_period`` (0.5 s), ``~record_dir`` (off). A line that
goes down is reopened every ``reconnect_period`` until it comes back; meanwhile uploads fail at
once with the reason.
"""

from __future__ import annotations

import os
import queue
import sys
import threading
import time
from pathlib import Path
from typing import Any, Callable

import rospy
import serial
from std_msgs.msg import Header

from fsa_evolve.errors import InputError
from fsa_evolve.msg import JasmineBridgeStatus, JasmineFitness, JasminePhenome, JasmineSensors, JasmineShadow
from fsa_evolve.ros.master import MasterWatch, master_pid
from fsa_evolve.srv import UploadPhenome, UploadPhenomeResponse
from fsa_evolve.swarm.onboard import ShadowEvaluator
from fsa_evolve.swarm.phenome import decode, read_phenome
from fsa_evolve.swarm.upload import RetryPolicy, receiver, upload
from fsa_evolve.swarm.wire import Frame, FrameParser, FrameType, parse_fitness, parse_status


class JasmineBridge:
    def __init__(self, get_param: Callable[..., Any]) -> None:
        self.port_name = str(get_param("~port", ""))
        if not self.port_name:
            raise InputError("~port", "the serial device of the base station is not set (e.g. _port:=/dev/ttyUSB0)")
        self.baud = int(get_param("~baud", 115200))
        self.reconnect_period = float(get_param("~reconnect_period", 1.0))
        self.retry = RetryPolicy(first_wait=float(get_param("~upload_first_wait", 0.1)),
                                 max_wait=float(get_param("~upload_max_wait", 0.5)),
                                 total=float(get_param("~upload_timeout", 10.0)))
        self.status_period = float(get_param("~status_period", 0.5))
        record = str(get_param("~record_dir", ""))
        self.record_dir = Path(record) if record else None
        shadow = str(get_param("~shadow", ""))
        self.shadow = ShadowEvaluator(read_phenome(shadow)) if shadow else None
        self.parser = FrameParser()
        self.port: serial.Serial | None = None
        self.reconnects = 0
        self.opened = 0
        self.last_error = ""
        self.robots: set[int] = set()
        self._publishers: dict[tuple[int, str], rospy.Publisher] = {}
        self._statuses: dict[int, queue.Queue] = {}
        self._upload_id = int.from_bytes(os.urandom(2), "big")  # a restarted bridge uses other ids
        self._write_lock = threading.Lock()
        self._upload_lock = threading.Lock()
        self.status = rospy.Publisher("~status", JasmineBridgeStatus, queue_size=1, latch=True)
        self.service = rospy.Service("~upload", UploadPhenome, self.upload)

    # --- the line ---

    def _open(self) -> bool:
        try:
            self.port = serial.Serial(self.port_name, self.baud, timeout=0.05)
        except (serial.SerialException, OSError) as exc:
            self.last_error = f"cannot open {self.port_name}: {exc}"
            return False
        self.opened += 1
        if self.opened > 1:
            self.reconnects += 1
        self.last_error = ""
        rospy.loginfo("jasmine bridge: %s open at %d baud", self.port_name, self.baud)
        return True

    def _drop(self, exc: Exception) -> None:
        self.last_error = f"{self.port_name}: line down ({exc})"
        rospy.logwarn("jasmine bridge: %s", self.last_error)
        try:
            if self.port is not None:
                self.port.close()
        except (serial.SerialException, OSError):
            pass
        self.port = None
        self.parser.end_of_stream()

    def spin(self) -> None:
        next_status = 0.0
        while not rospy.is_shutdown():
            now = time.monotonic()
            if now >= next_status:
                self.publish_status()
                next_status = now + self.status_period
            if self.port is None and not self._open():
                rospy.sleep(self.reconnect_period)
                continue
            try:
                data = self.port.read(max(1, self.port.in_waiting))  # at once, not after a timeout
            except (serial.SerialException, OSError) as exc:
                self._drop(exc)
                continue
            for frame in self.parser.feed(data):
                self.dispatch(frame)

    def publish_status(self) -> None:
        p = self.parser
        self.status.publish(JasmineBridgeStatus(
            header=Header(stamp=rospy.Time.now()), port=self.port_name, connected=self.port is not None,
            reconnects=self.reconnects, frames_good=p.good, frames_bad_crc=p.bad_crc, frames_truncated=p.truncated,
            frames_malformed=p.malformed, robots_seen=len(self.robots), last_error=self.last_error))

    # --- frames to topics ---

    def _publisher(self, robot: int, kind: str, msg_type: type) -> rospy.Publisher:
        key = (robot, kind)
        if key not in self._publishers:
            self._publishers[key] = rospy.Publisher(f"/jasmine/{robot}/{kind}", msg_type, queue_size=20,
                                                    latch=(kind == "phenome"))
        return self._publishers[key]

    def dispatch(self, frame: Frame) -> None:
        header = Header(stamp=rospy.Time.now())
        robot, payload = frame.robot, frame.payload
        self.robots.add(robot)
        if frame.type == FrameType.SENSORS and len(payload) == 6:
            self._publisher(robot, "sensors", JasmineSensors).publish(
                JasmineSensors(header=header, robot=robot, values=payload))
            if self.shadow is not None:
                state, instruction, param, fitness = self.shadow.step(robot, list(payload), time.monotonic())
                self._publisher(robot, "shadow", JasmineShadow).publish(JasmineShadow(
                    header=header, robot=robot, state=state, instruction=instruction, param=param, fitness=fitness))
            if self.record_dir is not None:
                self.record_dir.mkdir(parents=True, exist_ok=True)
                with open(self.record_dir / f"robot-{robot}.csv", "a") as handle:
                    handle.write(",".join(str(v) for v in payload) + "\n")
        elif frame.type == FrameType.FITNESS and len(payload) == 2:
            self._publisher(robot, "fitness", JasmineFitness).publish(
                JasmineFitness(header=header, robot=robot, fitness=parse_fitness(payload)))
        elif frame.type == FrameType.PHENOME:
            try:
                decode(payload, source=f"robot {robot}")
            except InputError as exc:
                rospy.logwarn_throttle(10, f"jasmine bridge: robot {robot} reports a bad phenome: {exc}")
                return
            self._publisher(robot, "phenome", JasminePhenome).publish(
                JasminePhenome(header=header, robot=robot, data=payload))
        elif frame.type == FrameType.UPLOAD_STATUS:
            reply = parse_status(payload)
            if reply is not None:
                self._statuses.setdefault(robot, queue.Queue()).put(reply)

    # --- upload ---

    def upload(self, request: Any) -> UploadPhenomeResponse:
        phenome = bytes(request.phenome)
        try:
            decode(phenome, source=f"phenome for robot {request.robot}")
        except InputError as exc:
            return UploadPhenomeResponse(installed=False, reason=str(exc))
        with self._upload_lock:
            statuses = self._statuses.setdefault(request.robot, queue.Queue())
            while not statuses.empty():
                statuses.get_nowait()
            port = self.port
            if port is None:
                return UploadPhenomeResponse(installed=False, reason=f"not connected: {self.last_error or 'line down'}")

            def send(frame: bytes) -> None:
                with self._write_lock:
                    try:
                        port.write(frame)
                        port.flush()
                    except serial.SerialException as exc:
                        raise OSError(str(exc)) from exc

            self._upload_id = (self._upload_id + 1) & 0xFFFF
            result = upload(send, receiver(statuses), request.robot, phenome, self._upload_id, self.retry)
        if result.retransmissions:
            rospy.loginfo("jasmine bridge: upload to robot %d: %d frames resent", request.robot,
                          result.retransmissions)
        return UploadPhenomeResponse(installed=result.installed, reason=result.reason,
                                     retransmissions=max(0, result.retransmissions))


def main() -> int:
    rospy.init_node("jasmine_bridge")
    since = master_pid()
    try:
        bridge = JasmineBridge(rospy.get_param)
    except InputError as exc:
        print(f"jasmine_bridge: error: {exc}", file=sys.stderr)
        return 2
    MasterWatch(since)
    rospy.loginfo("jasmine bridge on %s (pid %d)", bridge.port_name, os.getpid())
    bridge.spin()
    return 0
