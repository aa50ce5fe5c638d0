"""The host's side of a phenome upload over a lossy link (protocol version 2 of
``fsa_evolve.swarm.wire``): BEGIN until the robot answers, then the missing chunks and END
until it has them all, each wait longer than the last, all within a bounded total time.

Transport-independent: ``send`` writes one frame, ``receive(timeout)`` returns the next
UPLOAD_STATUS from the robot (or None when ``timeout`` seconds pass without one). The ROS
bridge passes its serial port and a queue filled by its reader; ``bench/bench_upload.py``
and the tests pass a pseudo-terminal.
"""

from __future__ import annotations

import queue
import threading
import time
from dataclasses import dataclass
from typing import Callable

from fsa_evolve.swarm.wire import FINAL, FrameParser, FrameType, StatusReply, UploadStatus, begin_frame, \
    chunk_count, chunk_frame, crc16, end_frame, parse_bitmap, parse_status


@dataclass(frozen=True)
class RetryPolicy:
    """How long to wait for a status: ``first_wait``, times ``backoff`` after each silence, at
    most ``max_wait``; the whole upload gives up after ``total`` seconds."""

    first_wait: float = 0.1
    backoff: float = 2.0
    max_wait: float = 0.5
    total: float = 10.0


@dataclass(frozen=True)
class UploadResult:
    """``installed``: the robot said so. An upload that ran out of time after every chunk and
    an END went out is ``unconfirmed``: the robot may have installed it and its answer been
    lost (its periodic PHENOME report, or another upload of the same bytes, tells)."""

    installed: bool
    status: UploadStatus | None  # the robot's last word, None if it never answered
    reason: str
    frames_sent: int
    retransmissions: int  # frames sent beyond the one pass a perfect line needs
    seconds: float
    unconfirmed: bool = False


def upload(send: Callable[[bytes], None], receive: Callable[[float], StatusReply | None], robot: int,
           phenome: bytes, upload_id: int, policy: RetryPolicy = RetryPolicy(),
           clock: Callable[[], float] = time.monotonic) -> UploadResult:
    """Upload ``phenome`` to ``robot`` under ``upload_id`` (16 bits); ``send`` may raise
    ``OSError`` (the line went down), which ends the upload with that reason."""
    start = clock()
    deadline = start + policy.total
    chunks = chunk_count(len(phenome))
    crc = crc16(phenome)
    sent = 0
    wait = policy.first_wait
    phase_begin = True  # until the robot acknowledges BEGIN
    missing = frozenset(range(chunks))
    resend_chunks = True
    last: StatusReply | None = None
    everything_sent = False  # every chunk and an END went out at least once since BEGIN was answered

    def result(installed: bool, reason: str, unconfirmed: bool = False) -> UploadResult:
        return UploadResult(installed, last.status if last else None, reason, sent, sent - (chunks + 2),
                            clock() - start, unconfirmed)

    while True:
        if clock() >= deadline:
            heard = f"last status {last.status.name.lower()}" if last else "no answer"
            if everything_sent:
                return result(False, f"unconfirmed: robot {robot} did not confirm the upload within {policy.total:g} s "
                              f"({heard}); it may have installed it: its phenome report tells", unconfirmed=True)
            return result(False, f"robot {robot} did not complete the upload within {policy.total:g} s ({heard})")
        try:
            if phase_begin:
                send(begin_frame(robot, upload_id, phenome))
                sent += 1
            else:
                if resend_chunks:
                    for k in sorted(missing):
                        send(chunk_frame(robot, upload_id, phenome, k))
                        sent += 1
                send(end_frame(robot, upload_id, crc))
                sent += 1
                everything_sent = everything_sent or resend_chunks
        except OSError as exc:
            return result(False, f"line down while sending: {exc}")
        reply = _await(receive, upload_id, min(wait, max(0.0, deadline - clock())), clock)
        if reply is None:  # BEGIN, END or the answer lost: say it again, a little later
            wait = min(wait * policy.backoff, policy.max_wait)
            resend_chunks = False
            continue
        last, wait = reply, policy.first_wait
        if reply.status in FINAL:
            return result(reply.status is UploadStatus.INSTALLED, f"{reply.status.name.lower()}: {reply.reason}"
                          if reply.status is not UploadStatus.INSTALLED else f"installed: {len(phenome)} bytes")
        if reply.status is UploadStatus.RECEIVING:
            phase_begin, missing, resend_chunks = False, parse_bitmap(reply.detail, chunks), True
        else:  # UNKNOWN_UPLOAD: the robot lost the upload (BEGIN never arrived, or it restarted)
            phase_begin, missing, resend_chunks = True, frozenset(range(chunks)), True
            everything_sent = False


def _await(receive: Callable[[float], StatusReply | None], upload_id: int, timeout: float,
           clock: Callable[[], float]) -> StatusReply | None:
    """The next status of this upload within ``timeout`` (statuses of other uploads are late
    answers to an earlier one: skipped)."""
    until = clock() + timeout
    while True:
        left = until - clock()
        if left <= 0:
            return None
        reply = receive(left)
        if reply is None:
            return None
        if reply.upload_id == upload_id:
            return reply


def receiver(statuses: queue.Queue) -> Callable[[float], StatusReply | None]:
    """``receive`` for ``upload`` from a queue that a reader thread fills with one robot's statuses."""

    def receive(timeout: float) -> StatusReply | None:
        try:
            return statuses.get(timeout=timeout)
        except queue.Empty:
            return None

    return receive


class SerialHost:
    """The host end of a serial line to a base station, for scripts and tests without ROS: a
    reader thread parses what arrives and keeps each robot's upload statuses for ``upload``."""

    def __init__(self, port: str, baud: int = 115200) -> None:
        import serial  # pyserial: only this class needs it

        self.port = serial.Serial(port, baud, timeout=0.05)
        self.parser = FrameParser()
        self._statuses: dict[int, queue.Queue] = {}
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._read, name="serial-host", daemon=True)
        self._thread.start()
        self._next_id = 0

    def _queue(self, robot: int) -> queue.Queue:
        with self._lock:
            return self._statuses.setdefault(robot, queue.Queue())

    def _read(self) -> None:
        while not self._stop.is_set():
            try:
                data = self.port.read(max(1, self.port.in_waiting))
            except (OSError, TypeError):  # closed under us
                return
            for frame in self.parser.feed(data):
                if frame.type == FrameType.UPLOAD_STATUS:
                    reply = parse_status(frame.payload)
                    if reply is not None:
                        self._queue(frame.robot).put(reply)

    def send(self, frame: bytes) -> None:
        self.port.write(frame)
        self.port.flush()

    def upload(self, robot: int, phenome: bytes, policy: RetryPolicy = RetryPolicy()) -> UploadResult:
        self._next_id = (self._next_id + 1) & 0xFFFF
        return upload(self.send, receiver(self._queue(robot)), robot, phenome, self._next_id, policy)

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=5)
        self.port.close()

    def __enter__(self) -> "SerialHost":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
