"""The serial wire protocol between a Jasmine base station and the host (the ROS bridge).

A frame on the wire::

    0x7E | robot | type | length (2 bytes, big-endian) | payload | CRC-16 (2 bytes, big-endian)

The CRC is CRC-16/CCITT-FALSE (polynomial 0x1021, initial 0xFFFF; ``binascii.crc_hqx``) over
robot, type, length and payload. After the start byte, every 0x7E or 0x7D is sent as 0x7D
followed by the byte XOR 0x20 (HDLC-style stuffing), so a start byte always begins a frame:
a frame cut short is recognised as soon as the next one starts, and dropped and counted,
never decoded; so is one whose CRC or length does not match.

Types, robot to host: ``SENSORS`` (six bytes h1..h6), ``FITNESS`` (signed 16-bit),
``PHENOME`` (the phenome now installed), ``UPLOAD_STATUS`` (below). Host to robot:
``REQUEST_PHENOME`` (empty) and the three upload frames.

Uploads (protocol version 2; all integers big-endian)::

    UPLOAD_BEGIN   version (1) | upload id (2) | length (2) | CRC-16 of the phenome (2)
    UPLOAD_CHUNK   upload id (2) | offset (2) | bytes offset .. offset + CHUNK (the last one shorter)
    UPLOAD_END     upload id (2) | CRC-16 of the phenome (2)
    UPLOAD_STATUS  upload id (2) | status (1) | missing-chunk bitmap (RECEIVING) or ASCII reason

A robot answers BEGIN and END with UPLOAD_STATUS; chunks are not answered. ``RECEIVING``
carries a bitmap of the chunks still missing (bit ``k % 8`` of byte ``k // 8`` for chunk
``k``), so the host resends only those (selective repeat) and then END again. The host
waits for each status with a growing timeout and repeats BEGIN or END when none comes, all
within a bounded total time (``fsa_evolve.swarm.upload``). Every step is idempotent: a
repeated BEGIN of the upload in progress keeps what arrived, a repeated chunk rewrites the
same bytes, a chunk or END of another upload id is ignored or answered ``UNKNOWN_UPLOAD``,
and an END or BEGIN repeated after the install answers ``INSTALLED`` again without
installing anything. A robot installs only when every chunk arrived, the CRC of the whole
phenome matches the one in BEGIN and END, and it decodes as a phenome; otherwise it keeps
its automaton and says why.
"""

from __future__ import annotations

import binascii
import struct
from dataclasses import dataclass, field
from enum import IntEnum

START, ESCAPE, FLIP = 0x7E, 0x7D, 0x20
MAX_PAYLOAD = 1024
CHUNK = 64


PROTOCOL_VERSION = 2
UPLOAD_MAX = 512  # the largest phenome (fsa_evolve.swarm.phenome.MAX_BYTES)


class FrameType(IntEnum):
    SENSORS = 0x01
    FITNESS = 0x02
    PHENOME = 0x03
    UPLOAD_STATUS = 0x05  # version 1's UPLOAD_ACK (0x04) is gone
    REQUEST_PHENOME = 0x10
    UPLOAD_BEGIN = 0x11
    UPLOAD_CHUNK = 0x12
    UPLOAD_END = 0x13


class UploadStatus(IntEnum):
    INSTALLED = 0
    RECEIVING = 1  # detail: the bitmap of chunks still missing
    BAD_CRC = 2  # the bytes arrived but their CRC is not the announced one: the upload is dropped
    INVALID = 3  # the bytes arrived intact but do not decode as a phenome: dropped
    UNKNOWN_UPLOAD = 4  # an END for no upload in progress: the host begins again
    UNSUPPORTED = 5  # another protocol version, or a length out of bounds


FINAL = frozenset({UploadStatus.INSTALLED, UploadStatus.BAD_CRC, UploadStatus.INVALID, UploadStatus.UNSUPPORTED})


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


def chunk_count(length: int, chunk: int = CHUNK) -> int:
    return -(-length // chunk)


def begin_frame(robot: int, upload_id: int, phenome: bytes, version: int = PROTOCOL_VERSION) -> bytes:
    return encode_frame(robot, FrameType.UPLOAD_BEGIN,
                        struct.pack(">BHHH", version, upload_id, len(phenome), crc16(phenome)))


def chunk_frame(robot: int, upload_id: int, phenome: bytes, k: int, chunk: int = CHUNK) -> bytes:
    offset = k * chunk
    return encode_frame(robot, FrameType.UPLOAD_CHUNK,
                        struct.pack(">HH", upload_id, offset) + phenome[offset:offset + chunk])


def end_frame(robot: int, upload_id: int, crc: int) -> bytes:
    return encode_frame(robot, FrameType.UPLOAD_END, struct.pack(">HH", upload_id, crc))


def upload_frames(robot: int, upload_id: int, phenome: bytes) -> list[bytes]:
    """BEGIN, every chunk and END of one upload, in order (one pass over a perfect line)."""
    return [begin_frame(robot, upload_id, phenome),
            *(chunk_frame(robot, upload_id, phenome, k) for k in range(chunk_count(len(phenome)))),
            end_frame(robot, upload_id, crc16(phenome))]


def missing_bitmap(missing: set[int] | frozenset[int], chunks: int) -> bytes:
    bitmap = bytearray(-(-chunks // 8))
    for k in missing:
        bitmap[k // 8] |= 1 << (k % 8)
    return bytes(bitmap)


def parse_bitmap(bitmap: bytes, chunks: int) -> frozenset[int]:
    return frozenset(k for k in range(min(chunks, 8 * len(bitmap))) if bitmap[k // 8] >> (k % 8) & 1)


def status_payload(upload_id: int, status: UploadStatus, detail: bytes | str = b"") -> bytes:
    if isinstance(detail, str):
        detail = detail.encode("ascii", "replace")[:200]
    return struct.pack(">HB", upload_id, int(status)) + detail


@dataclass(frozen=True)
class StatusReply:
    upload_id: int
    status: UploadStatus
    detail: bytes

    @property
    def reason(self) -> str:
        return self.detail.decode("ascii", "replace")


def parse_status(payload: bytes) -> StatusReply | None:
    """An UPLOAD_STATUS payload, or None if it is not one (too short, unknown status)."""
    if len(payload) < 3:
        return None
    upload_id, code = struct.unpack(">HB", payload[:3])
    try:
        status = UploadStatus(code)
    except ValueError:
        return None
    return StatusReply(upload_id, status, payload[3:])
