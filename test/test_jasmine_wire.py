"""The Jasmine wire protocol, a robot's upload logic and the simulated station on a real
pseudo-terminal, read and written through pyserial (no ROS)."""

from __future__ import annotations

import struct
import time
from pathlib import Path

import pytest
import serial
from hypothesis import given
from hypothesis import strategies as st

from fsa_evolve.swarm.cli import DEFAULT_START
from fsa_evolve.swarm.phenome import decode, encode, read_phenome
from fsa_evolve.swarm.station import JasmineFirmware, SimulatedStation
from fsa_evolve.swarm.wire import START, AckStatus, Frame, FrameParser, FrameType, crc16, encode_frame, \
    parse_ack, parse_fitness, upload_frames

HAND = encode(read_phenome(str(DEFAULT_START)))
OTHER = bytes((1, 2, 100, 0))  # one state: MOVE 100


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


def _upload(robot: JasmineFirmware, frames: list[bytes]) -> tuple[AckStatus, str]:
    answers = [a for f in _frames(frames) for a in robot.handle(f)]
    [ack] = _frames(answers)
    assert ack.type == FrameType.UPLOAD_ACK
    return parse_ack(ack.payload)


def test_a_robot_installs_an_upload_only_when_all_of_it_arrived_intact():
    robot = JasmineFirmware(1, HAND)
    status, reason = _upload(robot, upload_frames(1, OTHER))
    assert status is AckStatus.INSTALLED and robot.phenome == OTHER

    long = encode(read_phenome(str(DEFAULT_START)))
    frames = upload_frames(1, long, chunk=16)
    status, reason = _upload(robot, frames[:2] + frames[3:])  # a chunk lost
    assert status is AckStatus.INCOMPLETE and "16 of 53 bytes missing" in reason and robot.phenome == OTHER

    forged = frames[:-1] + [encode_frame(1, FrameType.UPLOAD_END, struct.pack(">H", crc16(long) ^ 1))]
    status, _ = _upload(robot, forged)
    assert status is AckStatus.BAD_CRC and robot.phenome == OTHER

    status, reason = _upload(robot, upload_frames(1, bytes((1, 2, 3, 1, 0x01, 9))))
    assert status is AckStatus.INVALID and "byte 5" in reason and robot.phenome == OTHER
    assert robot.installs == 1


def _read_frames(port: serial.Serial, want: int, timeout: float = 10.0) -> tuple[list[Frame], FrameParser]:
    parser, frames = FrameParser(), []
    deadline = time.monotonic() + timeout
    while len(frames) < want and time.monotonic() < deadline:
        frames += parser.feed(port.read(256))
    return frames, parser


def test_the_station_speaks_the_protocol_on_a_pseudo_terminal(tmp_path: Path):
    path = tmp_path / "jasmine"
    with SimulatedStation(path, {1: HAND, 2: HAND}, seed=1, period=0.05, fixed={2: [1, 2, 3, 4, 5, 6]}) as station:
        with serial.Serial(str(path), 115200, timeout=0.1) as port:
            frames, parser = _read_frames(port, 40)
            assert len(frames) >= 40 and parser.dropped == 0
            assert {f.robot for f in frames} == {1, 2}
            assert all(f.payload == bytes((1, 2, 3, 4, 5, 6)) for f in frames
                       if f.robot == 2 and f.type == FrameType.SENSORS)
            assert any(f.type == FrameType.FITNESS and parse_fitness(f.payload) > 0 for f in frames)
            for frame in upload_frames(1, OTHER):
                port.write(frame)
            deadline = time.monotonic() + 10
            acks = []
            parser = FrameParser()
            while not acks and time.monotonic() < deadline:
                acks = [f for f in parser.feed(port.read(256)) if f.type == FrameType.UPLOAD_ACK]
            assert acks and parse_ack(acks[0].payload)[0] is AckStatus.INSTALLED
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
