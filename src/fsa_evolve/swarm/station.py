"""Simulated Jasmine robots behind a serial base station, speaking ``fsa_evolve.swarm.wire``.

``JasmineFirmware`` is a robot's side of the protocol (report sensors, fitness and phenome;
install an upload only when all of it arrived, its CRC matches and it decodes).
``SimulatedStation`` puts robots on a pseudo-terminal, so the ROS bridge talks to it as to a
real base station: the robots run their automata in a small arena (``fsa_evolve.swarm.arena``),
and the station can corrupt frames and drop the line, for tests and demonstrations.
"""

from __future__ import annotations

import os
import struct
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fsa_evolve.errors import InputError
from fsa_evolve.swarm.arena import Arena, ArenaConfig, random_poses
from fsa_evolve.swarm.automaton import compiled_phenome
from fsa_evolve.swarm.onboard import SwarmConfig, calc_fitness_coll_avoid
from fsa_evolve.swarm.phenome import decode
from fsa_evolve.swarm.wire import AckStatus, Frame, FrameParser, FrameType, ack_payload, crc16, encode_frame, \
    fitness_payload, sensors_payload


@dataclass
class JasmineFirmware:
    """One robot's protocol logic and the few bytes of state it needs for an upload."""

    robot: int
    phenome: bytes
    fitness: int = 0
    _expected: int = -1
    _buffer: bytearray = field(default_factory=bytearray)
    _received: set[int] = field(default_factory=set)  # offsets of the chunks that arrived
    installs: int = 0

    def handle(self, frame: Frame) -> list[bytes]:
        """The frames this robot answers ``frame`` with."""
        t, p = frame.type, frame.payload
        if t == FrameType.REQUEST_PHENOME:
            return [encode_frame(self.robot, FrameType.PHENOME, self.phenome)]
        if t == FrameType.UPLOAD_BEGIN and len(p) == 2:
            self._expected = struct.unpack(">H", p)[0]
            self._buffer = bytearray(self._expected)
            self._received = set()
            return []
        if t == FrameType.UPLOAD_CHUNK and len(p) >= 2 and self._expected >= 0:
            offset = struct.unpack(">H", p[:2])[0]
            data = p[2:]
            if offset + len(data) <= self._expected:
                self._buffer[offset:offset + len(data)] = data
                self._received.update(range(offset, offset + len(data)))
            return []
        if t == FrameType.UPLOAD_END and len(p) == 2:
            return [encode_frame(self.robot, FrameType.UPLOAD_ACK, ack_payload(*self._finish(p)))]
        return []

    def _finish(self, payload: bytes) -> tuple[AckStatus, str]:
        expected, buffer, received = self._expected, bytes(self._buffer), self._received
        self._expected, self._buffer, self._received = -1, bytearray(), set()
        if expected < 0:
            return AckStatus.NOT_EXPECTED, "no upload in progress"
        if len(received) != expected:
            return AckStatus.INCOMPLETE, f"{expected - len(received)} of {expected} bytes missing"
        if crc16(buffer) != struct.unpack(">H", payload)[0]:
            return AckStatus.BAD_CRC, "CRC of the phenome does not match"
        try:
            decode(buffer, source=f"upload to robot {self.robot}")
        except InputError as exc:
            return AckStatus.INVALID, str(exc)
        self.phenome = buffer
        self.installs += 1
        return AckStatus.INSTALLED, f"{len(buffer)} bytes installed"


class SimulatedStation:
    """Robots on a pseudo-terminal. ``path`` is a symlink to the current terminal, so a dropped
    line (``disconnect``) can come back (``reconnect``) at the same path, as a USB station does.

    Every ``period`` seconds each robot steps its automaton in the arena and sends SENSORS and
    FITNESS frames (and PHENOME every ``phenome_every`` periods); ``corrupt`` is the chance
    that an outgoing frame has one byte flipped; robots in ``fixed`` send those sensor values
    always instead (a known pattern for tests).
    """

    def __init__(self, path: Path, robots: dict[int, bytes], *, seed: int = 0, period: float = 0.1,
                 corrupt: float = 0.0, fixed: dict[int, list[int]] | None = None, phenome_every: int = 10) -> None:
        self.path = Path(path)
        self.firmware = {rid: JasmineFirmware(rid, p) for rid, p in robots.items()}
        self.rng = np.random.default_rng(seed)
        self.period, self.corrupt, self.fixed = period, corrupt, fixed or {}
        self.phenome_every = phenome_every
        config = ArenaConfig()
        self.arena = Arena(config, random_poses(config, len(robots), self.rng), self.rng)
        self.arena.update_contacts()
        self.state = [0] * len(robots)
        self._running = [r.phenome for r in self.firmware.values()]  # a new phenome restarts in q0
        self.swarm = SwarmConfig()
        self.parser = FrameParser()
        self.sent = self.corrupted = 0
        self._fd: int | None = None
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.connect()

    # --- the line ---

    def connect(self) -> None:
        import tty

        master, slave = os.openpty()
        tty.setraw(master)
        tty.setraw(slave)
        os.set_blocking(master, False)
        name = os.ttyname(slave)
        tmp = self.path.with_name(self.path.name + ".new")
        if tmp.is_symlink() or tmp.exists():
            tmp.unlink()
        tmp.symlink_to(name)
        os.replace(tmp, self.path)
        with self._lock:
            self._fd, self._slave = master, slave

    def disconnect(self) -> None:
        with self._lock:
            if self._fd is not None:
                os.close(self._fd)
                os.close(self._slave)
                self._fd = None

    reconnect = connect

    # --- running ---

    def start(self) -> "SimulatedStation":
        self._thread = threading.Thread(target=self._run, name="jasmine-station", daemon=True)
        self._thread.start()
        return self

    def stop(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5)
        self.disconnect()

    def __enter__(self) -> "SimulatedStation":
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

    def _write(self, frame: bytes) -> None:
        if self.corrupt and self.rng.random() < self.corrupt:
            k = 1 + int(self.rng.integers(len(frame) - 1))
            frame = frame[:k] + bytes((frame[k] ^ (1 << int(self.rng.integers(8))),)) + frame[k + 1:]
            self.corrupted += 1
        with self._lock:
            if self._fd is None:
                return
            try:
                os.write(self._fd, frame)
                self.sent += 1
            except (BlockingIOError, OSError):
                pass

    def _read(self) -> bytes:
        with self._lock:
            if self._fd is None:
                return b""
            try:
                return os.read(self._fd, 4096)
            except (BlockingIOError, OSError):
                return b""

    def _run(self) -> None:
        tick = 0
        ids = list(self.firmware)
        while not self._stop.is_set():
            t0 = time.monotonic()
            for frame in self.parser.feed(self._read()):
                robot = self.firmware.get(frame.robot)
                if robot is not None:
                    for answer in robot.handle(frame):
                        self._write(answer)
            sensors = self._step()
            for k, rid in enumerate(ids):
                robot = self.firmware[rid]
                values = self.fixed.get(rid, sensors[k])
                self._write(encode_frame(rid, FrameType.SENSORS, sensors_payload(list(values))))
                self._write(encode_frame(rid, FrameType.FITNESS, fitness_payload(robot.fitness)))
                if tick % self.phenome_every == 0:
                    self._write(encode_frame(rid, FrameType.PHENOME, robot.phenome))
            tick += 1
            self._stop.wait(max(0.0, self.period - (time.monotonic() - t0)))

    def _step(self) -> list[list[int]]:
        robots = list(self.firmware.values())
        for k, r in enumerate(robots):
            if r.phenome is not self._running[k]:
                self._running[k], self.state[k] = r.phenome, 0
        compiled = [compiled_phenome(r.phenome) for r in robots]
        instr = np.array([c.instructions[q] for c, q in zip(compiled, self.state)])
        param = np.array([c.params[q] for c, q in zip(compiled, self.state)])
        self.arena.step(instr, param)
        sensors = self.arena.sense()
        fitness = np.array([r.fitness for r in robots], dtype=np.int64)
        fitness = calc_fitness_coll_avoid(fitness, instr, sensors, 0.0, 0.2, self.swarm)
        rows = sensors.tolist()
        self.state = [c.step[q](h) for c, q, h in zip(compiled, self.state, rows)]
        for r, f in zip(robots, fitness.tolist()):
            r.fitness = f
        return rows
