"""The serial wire protocol between a Jasmine base station and the host (the ROS bridge).

A frame on the wire::

    0x7E | robot | type | length (2 bytes, big-endian) | payload | CRC-16 (2 bytes, big-endian)

The CRC is CRC-16/CCITT-FALSE (polynomial 0x1021, initial 0xFFFF; ``binascii.crc_hqx``) over
robot, type, length and payload. After the start byte, every 0x7E or 0x7D is sent as 0x7D
followed by the byte XOR 0x20 (HDLC-style stuffing), so a start byte always begins a frame:
a frame cut short is recognised as soon as the next one starts, and dropped and counted,
never decoded; so is one whose CRC or length does not match.

Types: robot to host ``SENSORS`` (six bytes h1..h6), ``FITNESS`` (signed 16-bit), ``PHENOME``
(the phenome now installed), ``UPLOAD_ACK`` (status byte, then a reason in ASCII); host to
robot ``REQUEST_PHENOME`` (empty), ``UPLOAD_BEGIN`` (total length, 2 bytes), ``UPLOAD_CHUNK``
(offset, 2 bytes, then at most ``CHUNK`` bytes) and ``UPLOAD_END`` (the CRC-16 of the whole
phenome). A robot installs an upload only when every byte arrived, its CRC matches and it
decodes as a phenome; otherwise it keeps its automaton and says why.
"""

from __future__ import annotations

import binascii
import struct
from dataclasses import dataclass, field
from enum import IntEnum

START, ESCAPE, FLIP = 0x7E, 0x7D, 0x20
MAX_PAYLOAD = 1024
CHUNK = 64


class FrameType(IntEnum):
    SENSORS = 0x01
    FITNESS = 0x02
    PHENOME = 0x03
    UPLOAD_ACK = 0x04
    REQUEST_PHENOME = 0x10
    UPLOAD_BEGIN = 0x11
    UPLOAD_CHUNK = 0x12
    UPLOAD_END = 0x13


class AckStatus(IntEnum):
    INSTALLED = 0
    INCOMPLETE = 1
    BAD_CRC = 2
    INVALID = 3
    NOT_EXPECTED = 4


@dataclass(frozen=True)
class Frame:
    robot: int
    type: int
    payload: bytes


def crc16(data: bytes) -> int:
    return binascii.crc_hqx(data, 0xFFFF)


def _stuff(data: bytes) -> bytes:
    out = bytearray()
    for b in data:
        if b in (START, ESCAPE):
            out += bytes((ESCAPE, b ^ FLIP))
        else:
            out.append(b)
    return bytes(out)


def encode_frame(robot: int, type_: int, payload: bytes = b"") -> bytes:
    if not 0 <= robot <= 255 or not 0 <= type_ <= 255:
        raise ValueError("robot and type are bytes")
    if len(payload) > MAX_PAYLOAD:
        raise ValueError(f"payload of {len(payload)} bytes; at most {MAX_PAYLOAD}")
    body = bytes((robot, type_)) + struct.pack(">H", len(payload)) + payload
    return bytes((START,)) + _stuff(body + struct.pack(">H", crc16(body)))


@dataclass
class FrameParser:
    """Feed it bytes as they arrive; it returns the complete, intact frames."""

    good: int = 0
    bad_crc: int = 0
    truncated: int = 0  # a frame that a new start byte (or a bad length) cut short
    malformed: int = 0  # an escape not followed by a stuffed byte, or a length beyond MAX_PAYLOAD
    noise: int = 0  # bytes outside any frame
    _body: bytearray | None = field(default=None, repr=False)
    _escaped: bool = field(default=False, repr=False)

    @property
    def dropped(self) -> int:
        return self.bad_crc + self.truncated + self.malformed

    def feed(self, data: bytes) -> list[Frame]:
        frames = []
        for b in data:
            if b == START:
                if self._body:
                    self.truncated += 1
                self._body, self._escaped = bytearray(), False
                continue
            if self._body is None:
                self.noise += 1
                continue
            if self._escaped:
                b ^= FLIP
                self._escaped = False
                if b not in (START, ESCAPE):
                    self.malformed += 1
                    self._body = None
                    continue
            elif b == ESCAPE:
                self._escaped = True
                continue
            self._body.append(b)
            frame = self._complete()
            if frame is not None:
                frames.append(frame)
        return frames

    def _complete(self) -> Frame | None:
        body = self._body
        assert body is not None
        if len(body) < 4:
            return None
        length = struct.unpack(">H", body[2:4])[0]
        if length > MAX_PAYLOAD:
            self.malformed += 1
            self._body = None
            return None
        if len(body) < 4 + length + 2:
            return None
        self._body = None
        payload, crc = bytes(body[4:4 + length]), struct.unpack(">H", body[4 + length:])[0]
        if crc16(bytes(body[:4 + length])) != crc:
            self.bad_crc += 1
            return None
        self.good += 1
        return Frame(body[0], body[1], payload)

    def end_of_stream(self) -> None:
        """The link went down: a frame in progress is cut short."""
        if self._body:
            self.truncated += 1
        self._body, self._escaped = None, False


# --- payloads -------------------------------------------------------------------------------------


def sensors_payload(values: list[int]) -> bytes:
    return bytes(values)


def fitness_payload(fitness: int) -> bytes:
    return struct.pack(">h", max(-32768, min(32767, int(fitness))))


def parse_fitness(payload: bytes) -> int:
    return struct.unpack(">h", payload)[0]


def upload_frames(robot: int, phenome: bytes, chunk: int = CHUNK) -> list[bytes]:
    """The frames that upload a phenome to a robot, in order."""
    frames = [encode_frame(robot, FrameType.UPLOAD_BEGIN, struct.pack(">H", len(phenome)))]
    for offset in range(0, len(phenome), chunk):
        frames.append(encode_frame(robot, FrameType.UPLOAD_CHUNK,
                                   struct.pack(">H", offset) + phenome[offset:offset + chunk]))
    frames.append(encode_frame(robot, FrameType.UPLOAD_END, struct.pack(">H", crc16(phenome))))
    return frames


def ack_payload(status: AckStatus, reason: str = "") -> bytes:
    return bytes((int(status),)) + reason.encode("ascii", "replace")[:200]


def parse_ack(payload: bytes) -> tuple[AckStatus, str]:
    if not payload:
        return AckStatus.INVALID, "empty acknowledgement"
    try:
        status = AckStatus(payload[0])
    except ValueError:
        return AckStatus.INVALID, f"unknown status {payload[0]}"
    return status, payload[1:].decode("ascii", "replace")
