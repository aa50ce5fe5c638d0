"""The Jasmine wire protocol, a robot's upload logic and the simulated station on a real
pseudo-terminal, read and written through pyserial (no ROS)."""

from __future__ import annotations

import struct
import time
from pathlib import Path

import numpy as np
import pytest
import serial
from hypothesis import given, settings
from hypothesis import strategies as st

from fsa_evolve.swarm.cli import DEFAULT_START
from fsa_evolve.swarm.phenome import decode, encode, read_phenome
from fsa_evolve.swarm.station import JasmineFirmware, SimulatedStation
from fsa_evolve.swarm.upload import RetryPolicy, SerialHost, UploadResult, upload
from fsa_evolve.swarm.wire import START, Frame, FrameParser, FrameType, StatusReply, UploadStatus, begin_frame, \
    crc16, encode_frame, end_frame, parse_bitmap, parse_fitness, parse_status, upload_frames

HAND = encode(read_phenome(str(DEFAULT_START)))
OTHER = bytes((1, 2, 100, 0))  # one state: MOVE 100


def sized(length: int, param: int = 7) -> bytes:
    """A valid phenome of ``length`` bytes (even, 4 to 512): one MOVE state with always-true loops."""
    k = (length - 4) // 2
    return bytes((1, 2, param, k)) + bytes((1, 1)) * k


def test_crc_is_crc16_ccitt_false():
    assert crc16(b"123456789") == 0x29B1


@given(st.integers(0, 255), st.integers(0, 255), st.binary(max_size=600))
def test_frames_round_trip_and_start_bytes_appear_only_at_frame_starts(robot, type_, payload):
    wire = encode_frame(robot, type_, payload)
    assert wire[0] == START and START not in wire[1:]
    parser = FrameParser()
    frames = [f for b in wire for f in parser.feed(bytes((b,)))]  # byte by byte
    assert frames == [Frame(robot, type_, payload)] and parser.dropped == 0


@given(st.binary(min_size=1, max_size=80), st.integers(0, 10_000), st.integers(1, 255))
def test_a_corrupted_frame_is_dropped_and_never_decoded(payload, where, flip):
    wire = bytearray(encode_frame(7, FrameType.SENSORS, payload))
    k = 1 + where % (len(wire) - 1)
    wire[k] ^= flip
    parser = FrameParser()
    frames = parser.feed(bytes(wire) + encode_frame(7, FrameType.FITNESS, b"\x00\x05"))
    assert frames[-1] == Frame(7, FrameType.FITNESS, b"\x00\x05")
    assert Frame(7, FrameType.SENSORS, payload) not in frames


def test_a_frame_cut_short_is_counted_and_the_next_one_survives():
    good = encode_frame(3, FrameType.FITNESS, b"\x01\x02")
    parser = FrameParser()
    frames = parser.feed(encode_frame(3, FrameType.SENSORS, bytes(6))[:6] + good)
    assert frames == [Frame(3, FrameType.FITNESS, b"\x01\x02")]
    assert parser.truncated == 1 and parser.good == 1
    parser.feed(good[:5])
    parser.end_of_stream()
    assert parser.truncated == 2


def _frames(wire: list[bytes]) -> list[Frame]:
    parser = FrameParser()
    return [f for w in wire for f in parser.feed(w)]


def _answers(robot: JasmineFirmware, frames: list[bytes]) -> list[StatusReply]:
    return [parse_status(a.payload) for a in _frames([x for f in _frames(frames) for x in robot.handle(f)])]


def test_a_robot_installs_an_upload_only_when_all_of_it_arrived_intact():
    robot = JasmineFirmware(1, HAND)
    *_, done = _answers(robot, upload_frames(1, 7, OTHER))
    assert done == StatusReply(7, UploadStatus.INSTALLED, b"4 bytes installed") and robot.phenome == OTHER

    longer = sized(160)  # chunks 0, 1, 2
    frames = upload_frames(1, 8, longer)
    begun, end = _answers(robot, frames[:2] + frames[3:])  # chunk 1 lost
    assert begun.status is UploadStatus.RECEIVING and parse_bitmap(begun.detail, 3) == {0, 1, 2}
    assert end.status is UploadStatus.RECEIVING and parse_bitmap(end.detail, 3) == {1}
    assert robot.phenome == OTHER

    forged = frames[:-1] + [end_frame(1, 8, crc16(longer) ^ 1)]
    *_, done = _answers(robot, forged)
    assert done.status is UploadStatus.BAD_CRC and robot.phenome == OTHER

    *_, done = _answers(robot, upload_frames(1, 9, bytes((1, 2, 3, 1, 0x01, 9))))
    assert done.status is UploadStatus.INVALID and "byte 5" in done.reason and robot.phenome == OTHER
    assert robot.installs == 1
    [lost] = _answers(robot, [end_frame(1, 10, 0)])
    assert lost.status is UploadStatus.UNKNOWN_UPLOAD
    [old] = _answers(robot, [begin_frame(1, 11, OTHER, version=1)])
    assert old.status is UploadStatus.UNSUPPORTED and "version 1" in old.reason


def test_an_install_is_idempotent():
    robot = JasmineFirmware(1, HAND)
    frames = upload_frames(1, 3, OTHER)
    *_, done = _answers(robot, frames + frames[-1:] + frames)  # END twice, then the whole upload again
    assert done.status is UploadStatus.INSTALLED and robot.installs == 1 and robot.phenome == OTHER
    *_, again = _answers(robot, [frames[-1]])
    assert again.status is UploadStatus.INSTALLED and "already" in again.reason and robot.installs == 1


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 2), st.integers(0, 30)), max_size=80))
def test_whatever_arrives_in_whatever_order_a_robot_holds_a_whole_phenome_it_was_sent(picks):
    """Frames of three uploads (old phenome, new phenome, a phenome with a forged CRC),
    delivered in any order, repeated or lost: the robot never holds anything but a phenome
    it started with or was sent whole, and installs no more often than uploads completed."""
    a, b = sized(200), sized(150)
    uploads = [upload_frames(1, 1, OTHER), upload_frames(1, 2, a), upload_frames(1, 3, b)]
    uploads[2][-1] = end_frame(1, 3, crc16(b) ^ 0x55)
    robot = JasmineFirmware(1, HAND)
    seen = {HAND}
    for which, k in picks:
        frames = uploads[which]
        robot.handle(_frames([frames[k % len(frames)]])[0])
        seen.add(robot.phenome)
        assert robot.phenome in (HAND, OTHER, a)
    assert robot.installs <= 2


class _LossyLoopback:
    """Host and robot joined by a link that flips a bit in a share of the frames each way, on a
    virtual clock: exact and fast (no threads, no sleeping)."""

    def __init__(self, robot: JasmineFirmware, corrupt: float, seed: int) -> None:
        self.robot, self.corrupt, self.rng = robot, corrupt, np.random.default_rng(seed)
        self.now = 0.0
        self.pending: list[StatusReply] = []

    def _carry(self, frame: bytes) -> list[Frame]:
        if self.rng.random() < self.corrupt:
            k = 1 + int(self.rng.integers(len(frame) - 1))
            frame = frame[:k] + bytes((frame[k] ^ (1 << int(self.rng.integers(8))),)) + frame[k + 1:]
        return FrameParser().feed(frame)

    def send(self, frame: bytes) -> None:
        self.now += 0.001
        for f in self._carry(frame):
            for answer in self.robot.handle(f):
                self.pending += [parse_status(g.payload) for g in self._carry(answer)]

    def receive(self, timeout: float) -> StatusReply | None:
        if self.pending:
            return self.pending.pop(0)
        self.now += timeout
        return None

    def upload(self, phenome: bytes, upload_id: int, policy: RetryPolicy = RetryPolicy()) -> UploadResult:
        return upload(self.send, self.receive, self.robot.robot, phenome, upload_id, policy, clock=lambda: self.now)


@pytest.mark.parametrize("corrupt", [0.0, 0.1, 0.3])
def test_uploads_over_a_noisy_link_are_installed_whole(corrupt):
    robot = JasmineFirmware(1, HAND)
    link = _LossyLoopback(robot, corrupt, seed=int(corrupt * 100))
    results = [link.upload(sized(2 * k + 4, param=k % 250 + 1), k) for k in range(1, 201)]
    assert all(r.installed for r in results), [r.reason for r in results if not r.installed][:3]
    assert robot.installs == 200 and robot.phenome == sized(404, param=201)
    retransmitted = sum(r.retransmissions for r in results)
    assert (retransmitted == 0) == (corrupt == 0.0)


def test_an_upload_whose_answer_is_lost_is_unconfirmed_never_wrong():
    """At 50 % corruption many uploads run out of time; whatever they say, the robot holds the
    new phenome when they say installed, the old one when they say not, one of the two when
    they say unconfirmed, and some unconfirmed ones were in fact installed (the answer lost)."""
    robot = JasmineFirmware(1, HAND)
    link = _LossyLoopback(robot, 0.5, seed=4)
    said = {"installed": 0, "not": 0, "unconfirmed": 0, "unconfirmed but installed": 0}
    for k in range(1, 301):
        before, new = robot.phenome, sized(512, param=k % 250 + 1)
        result = link.upload(new, k)
        if result.installed:
            assert robot.phenome == new and not result.unconfirmed
            said["installed"] += 1
        elif result.unconfirmed:
            assert robot.phenome in (before, new) and result.reason.startswith("unconfirmed: ")
            said["unconfirmed"] += 1
            said["unconfirmed but installed"] += robot.phenome == new
        else:
            assert robot.phenome == before
            said["not"] += 1
    assert said["unconfirmed but installed"] > 0 and said["not"] > 0 and said["installed"] > 200, said


def test_an_upload_gives_up_within_its_total_time_and_says_why():
    robot = JasmineFirmware(1, HAND)
    link = _LossyLoopback(robot, 1.0, seed=0)  # every frame corrupted
    result = link.upload(OTHER, 1, RetryPolicy(first_wait=0.1, max_wait=1.0, total=10.0))
    assert not result.installed and result.status is None and robot.phenome == HAND
    assert "did not complete the upload within 10 s (no answer)" in result.reason
    # BEGIN at 0, 0.1, 0.3, 0.7 and 1.5 s (waits doubling from 0.1 s), then every second up to
    # 9.5 s (the link adds 1 ms a frame): 13 BEGINs, and it ends at the deadline, not past it
    assert result.frames_sent == 13 and link.now == pytest.approx(10.0)


def _read_frames(port: serial.Serial, want: int, timeout: float = 10.0) -> tuple[list[Frame], FrameParser]:
    parser, frames = FrameParser(), []
    deadline = time.monotonic() + timeout
    while len(frames) < want and time.monotonic() < deadline:
        frames += parser.feed(port.read(256))
    return frames, parser


def test_the_station_speaks_the_protocol_on_a_pseudo_terminal(tmp_path: Path):
    path = tmp_path / "jasmine"
    with SimulatedStation(path, {1: HAND, 2: HAND}, seed=1, period=0.05, fixed={2: [1, 2, 3, 4, 5, 6]}) as station:
        with SerialHost(str(path)) as host:
            result = host.upload(1, OTHER)
        assert result.installed and result.retransmissions == 0, result
        with serial.Serial(str(path), 115200, timeout=0.1) as port:
            frames, parser = _read_frames(port, 40)
            assert len(frames) >= 40 and parser.dropped == 0
            assert {f.robot for f in frames} == {1, 2}
            assert all(f.payload == bytes((1, 2, 3, 4, 5, 6)) for f in frames
                       if f.robot == 2 and f.type == FrameType.SENSORS)
            assert any(f.type == FrameType.FITNESS and parse_fitness(f.payload) > 0 for f in frames)
            assert station.firmware[1].phenome == OTHER
        station.disconnect()
        with pytest.raises(serial.SerialException):
            serial.Serial(str(path), 115200, timeout=0.1).read(10)
        station.reconnect()
        with serial.Serial(str(path), 115200, timeout=0.1) as port:
            frames, _ = _read_frames(port, 4)
            assert len(frames) >= 4


def test_the_station_corrupts_frames_when_asked_and_the_parser_drops_them(tmp_path: Path):
    path = tmp_path / "jasmine"
    with SimulatedStation(path, {2: HAND}, seed=2, period=0.02, corrupt=0.3, fixed={2: [9, 8, 7, 6, 5, 4]}):
        with serial.Serial(str(path), 115200, timeout=0.1) as port:
            frames, parser = _read_frames(port, 60)
    assert parser.dropped > 0
    sensors = [f.payload for f in frames if f.type == FrameType.SENSORS]
    assert sensors and all(p == bytes((9, 8, 7, 6, 5, 4)) for p in sensors)
    decode(next(f.payload for f in frames if f.type == FrameType.PHENOME))


def test_uploads_through_the_station_survive_corruption_both_ways(tmp_path: Path):
    path = tmp_path / "jasmine"
    with SimulatedStation(path, {1: HAND}, seed=4, period=0.05, corrupt=0.3) as station:
        with SerialHost(str(path)) as host:
            results = [host.upload(1, sized(512, param=k + 1), RetryPolicy(total=60.0)) for k in range(8)]
        assert [r.installed for r in results] == [True] * 8, [r.reason for r in results]
        assert station.firmware[1].phenome == sized(512, param=8) and station.firmware[1].installs == 8
        assert station.corrupted_in > 0 and station.corrupted > 0
        assert sum(r.retransmissions for r in results) > 0
