"""Simulated Jasmine robots behind a serial base station, speaking ``fsa_evolve.swarm.wire``.

``JasmineFirmware`` is a robot's side of the protocol (report sensors, fitness and phenome;
install an upload only when all of it arrived, its CRC matches and it decodes).
``SimulatedStation`` puts robots on a pseudo-terminal, so the ROS bridge talks to it as to a
real base station: the robots run their automata in a small arena (``fsa_evolve.swarm.arena``),
and the station can corrupt frames and drop the line, for tests and demonstrations.
"""

from __future__ import annotations

import os
import select
import struct
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fsa_evolve.errors import InputError
from fsa_evolve.streams import make_rng
from fsa_evolve.swarm.arena import Arena, ArenaConfig, random_poses
from fsa_evolve.swarm.onboard import SwarmConfig, actions, after_move
from fsa_evolve.swarm.phenome import compiled_phenome, decode
from fsa_evolve.swarm.wire import CHUNK, PROTOCOL_VERSION, UPLOAD_MAX, Frame, FrameParser, FrameType, UploadStatus, \
    chunk_count, crc16, encode_frame, fitness_payload, missing_bitmap, sensors_payload, status_payload


@dataclass
class _Transfer:
    upload_id: int
    length: int
    crc: int
    buffer: bytearray
    missing: set[int]


@dataclass
class JasmineFirmware:
    """One robot's side of the protocol (version 2 uploads of ``fsa_evolve.swarm.wire``) and
    the bytes of state it keeps for an upload: the transfer in progress (id, length, CRC, a
    512-byte buffer, the missing-chunk bitmap) and the (id, length, CRC) of the last install,
    so that a repeated END is answered without installing again."""

    robot: int
    phenome: bytes
    fitness: int = 0
    installs: int = 0
    _transfer: _Transfer | None = field(default=None, repr=False)
    _installed: tuple[int, int, int] | None = field(default=None, repr=False)

    def handle(self, frame: Frame) -> list[bytes]:
        """The frames this robot answers ``frame`` with."""
        t, p = frame.type, frame.payload
        if t == FrameType.REQUEST_PHENOME:
            return [encode_frame(self.robot, FrameType.PHENOME, self.phenome)]
        if t == FrameType.UPLOAD_BEGIN and len(p) == 7:
            return [self._status(*self._begin(*struct.unpack(">BHHH", p)))]
        if t == FrameType.UPLOAD_CHUNK and len(p) >= 4:
            self._chunk(*struct.unpack(">HH", p[:4]), p[4:])
            return []
        if t == FrameType.UPLOAD_END and len(p) == 4:
            return [self._status(*self._end(*struct.unpack(">HH", p)))]
        return []

    def _status(self, upload_id: int, status: UploadStatus, detail: bytes | str) -> bytes:
        return encode_frame(self.robot, FrameType.UPLOAD_STATUS, status_payload(upload_id, status, detail))

    def _receiving(self, t: _Transfer) -> tuple[int, UploadStatus, bytes]:
        return t.upload_id, UploadStatus.RECEIVING, missing_bitmap(t.missing, chunk_count(t.length))

    def _begin(self, version: int, upload_id: int, length: int, crc: int) -> tuple[int, UploadStatus, bytes | str]:
        if version != PROTOCOL_VERSION:
            return upload_id, UploadStatus.UNSUPPORTED, f"protocol version {version}; this robot speaks " \
                                                        f"{PROTOCOL_VERSION}"
        if not 1 <= length <= UPLOAD_MAX:
            return upload_id, UploadStatus.UNSUPPORTED, f"a phenome of {length} bytes; 1 to {UPLOAD_MAX}"
        t = self._transfer
        if t is not None and (t.upload_id, t.length, t.crc) == (upload_id, length, crc):
            return self._receiving(t)  # BEGIN again: keep what arrived
        if self._installed == (upload_id, length, crc):
            return upload_id, UploadStatus.INSTALLED, "already installed"
        self._transfer = t = _Transfer(upload_id, length, crc, bytearray(length), set(range(chunk_count(length))))
        return self._receiving(t)

    def _chunk(self, upload_id: int, offset: int, data: bytes) -> None:
        t = self._transfer
        if t is None or t.upload_id != upload_id or offset % CHUNK or offset >= t.length:
            return
        if len(data) != min(CHUNK, t.length - offset):
            return
        t.buffer[offset:offset + len(data)] = data
        t.missing.discard(offset // CHUNK)

    def _end(self, upload_id: int, crc: int) -> tuple[int, UploadStatus, bytes | str]:
        t = self._transfer
        if t is None or t.upload_id != upload_id:
            if self._installed is not None and self._installed[0] == upload_id and self._installed[2] == crc:
                return upload_id, UploadStatus.INSTALLED, "already installed"
            return upload_id, UploadStatus.UNKNOWN_UPLOAD, "no such upload in progress"
        if crc != t.crc:
            self._transfer = None
            return upload_id, UploadStatus.BAD_CRC, "END announces another CRC than BEGIN"
        if t.missing:
            return self._receiving(t)
        self._transfer = None
        buffer = bytes(t.buffer)
        if crc16(buffer) != t.crc:
            return upload_id, UploadStatus.BAD_CRC, "CRC of the phenome does not match"
        try:
            decode(buffer, source=f"upload to robot {self.robot}")
        except InputError as exc:
            return upload_id, UploadStatus.INVALID, str(exc)
        self.phenome = buffer
        self.installs += 1
        self._installed = (upload_id, t.length, t.crc)
        return upload_id, UploadStatus.INSTALLED, f"{len(buffer)} bytes installed"


class SimulatedStation:
    """Robots on a pseudo-terminal. ``path`` is a symlink to the current terminal, so a dropped
    line (``disconnect``) can come back (``reconnect``) at the same path, as a USB station does.

    Every ``period`` seconds each robot steps its automaton in the arena and sends SENSORS and
    FITNESS frames (and PHENOME every ``phenome_every`` periods); frames from the host are
    answered as soon as they arrive. ``corrupt`` is the chance that a frame, in either
    direction, has one bit flipped on the way (the receiving parser then drops it: CRC-16
    detects every single-bit error); robots in ``fixed`` send those sensor values always
    instead (a known pattern for tests).
    """

    def __init__(self, path: Path, robots: dict[int, bytes], *, seed: int = 0, period: float = 0.1,
                 corrupt: float = 0.0, fixed: dict[int, list[int]] | None = None, phenome_every: int = 10) -> None:
        self.path = Path(path)
        self.firmware = {rid: JasmineFirmware(rid, p) for rid, p in robots.items()}
        self.rng = make_rng(seed)  # the seed's root stream: the corruption of the simulated link
        self.period, self.corrupt, self.fixed = period, corrupt, fixed or {}
        self.phenome_every = phenome_every
        config = ArenaConfig()
        self.arena = Arena(config, random_poses(config, len(robots), self.rng), self.rng)
        self.arena.update_contacts()
        self.state = [0] * len(robots)
        self._running = [r.phenome for r in self.firmware.values()]  # a new phenome restarts in q0
        self.swarm = SwarmConfig()
        self.parser = FrameParser()
        self.sent = self.corrupted = self.received = self.corrupted_in = 0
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

    def _flip(self, frame: bytes) -> bytes:
        k = 1 + int(self.rng.integers(len(frame) - 1))
        return frame[:k] + bytes((frame[k] ^ (1 << int(self.rng.integers(8))),)) + frame[k + 1:]

    def _write(self, frame: bytes) -> None:
        if self.corrupt and self.rng.random() < self.corrupt:
            frame = self._flip(frame)
            self.corrupted += 1
        with self._lock:
            if self._fd is None:
                return
            try:
                os.write(self._fd, frame)
                self.sent += 1
            except (BlockingIOError, OSError):
                pass

    def _read(self, timeout: float) -> bytes:
        """What the host sent, waiting at most ``timeout`` seconds for the first byte."""
        with self._lock:
            fd = self._fd
        if fd is None:
            self._stop.wait(timeout)
            return b""
        try:
            ready, _, _ = select.select([fd], [], [], timeout)
        except (OSError, ValueError):  # the line was dropped meanwhile
            return b""
        if not ready:
            return b""
        with self._lock:
            if self._fd != fd:
                return b""
            try:
                return os.read(fd, 4096)
            except (BlockingIOError, OSError):
                return b""

    def _inbound(self, data: bytes) -> list[Frame]:
        frames = []
        for frame in self.parser.feed(data):
            self.received += 1
            if self.corrupt and self.rng.random() < self.corrupt:
                self.corrupted_in += 1  # the bit flipped on the way: what the robot's parser makes of it
                frames += FrameParser().feed(self._flip(encode_frame(frame.robot, frame.type, frame.payload)))
            else:
                frames.append(frame)
        return frames

    def _run(self) -> None:
        tick = 0
        ids = list(self.firmware)
        next_tick = time.monotonic()
        while not self._stop.is_set():
            now = time.monotonic()
            if now >= next_tick:
                next_tick = max(next_tick + self.period, now)
                self._tick(ids, tick)
                tick += 1
            for frame in self._inbound(self._read(min(0.05, max(0.0, next_tick - time.monotonic())))):
                robot = self.firmware.get(frame.robot)
                if robot is not None:
                    for answer in robot.handle(frame):
                        self._write(answer)

    def _tick(self, ids: list[int], tick: int) -> None:
        sensors = self._step(tick)
        for k, rid in enumerate(ids):
            robot = self.firmware[rid]
            values = self.fixed.get(rid, sensors[k])
            self._write(encode_frame(rid, FrameType.SENSORS, sensors_payload(list(values))))
            self._write(encode_frame(rid, FrameType.FITNESS, fitness_payload(robot.fitness)))
            if tick % self.phenome_every == 0:
                self._write(encode_frame(rid, FrameType.PHENOME, robot.phenome))

    def _step(self, tick: int) -> list[list[int]]:
        """Tick ``tick`` (from 0) of every robot, in simulated time: the arena's tick per tick,
        whatever the station's ``period`` on the wall clock."""
        robots = list(self.firmware.values())
        for k, r in enumerate(robots):
            if r.phenome is not self._running[k]:
                self._running[k], self.state[k] = r.phenome, 0
        compiled = [compiled_phenome(r.phenome) for r in robots]
        instr, param = actions(compiled, self.state)
        self.arena.step(instr, param)
        sensors = self.arena.sense()
        dt = self.arena.c.tick
        fitness, self.state = after_move(compiled, self.state, np.array([r.fitness for r in robots], dtype=np.int64),
                                         instr, sensors, tick * dt, (tick + 1) * dt, self.swarm)
        for r, f in zip(robots, fitness.tolist()):
            r.fitness = f
        return sensors.tolist()
