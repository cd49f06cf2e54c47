"""A timestamped log of every CAN frame a chain sent and received: inspect, save, load, replay.

Entries are python-can :class:`can.Message` objects (``timestamp`` in s since the epoch, ``is_rx``
False for frames the host sent, True for frames it received), so the files are python-can's: the
format follows the suffix (``.log`` candump, ``.asc`` Vector ASC, ``.blf``, ``.csv``, ``.trc``; see
:class:`can.Logger`), with the direction kept (``R``/``T`` in candump files, ``Rx``/``Tx`` in ASC).
:meth:`FrameLog.replay` sends the host's frames again with their recorded timing
(:class:`can.MessageSync`), e.g. onto a simulated chain, to re-run a session.

Examples
--------
>>> from redkin.hardware.log import FrameLog
>>> from redkin.hardware import protocol as P
>>> log = FrameLog()
>>> log.add(P.move_step(3, 0.5, 10), rx=False, timestamp=100.0)
>>> log.add(P.ack_frame(3, bytes.fromhex("0b100000003f0000")), rx=True, timestamp=100.0004)
>>> print(log.text())
0.000000 T 0E3#0B100000003F0A00  SET m3 SET_MOTION FSTEP_EXT pos=0.5 rad t=10 ms
0.000400 R 0A3#0B100000003F0000  ACK m3 SET_MOTION FSTEP_EXT pos=0.5 rad state=0
"""
from __future__ import annotations

import os
import threading
import time
from typing import TYPE_CHECKING, Iterable

import can

from .._io import atomic_file
from . import protocol as P

if TYPE_CHECKING:
    from .clock import RealClock, VirtualClock

__all__ = ["FrameLog", "message"]


def message(frame, timestamp=None, rx=False) -> can.Message:
    """A python-can message of a :class:`~redkin.hardware.protocol.Frame` (11-bit id, DLC = len(data))."""
    return can.Message(arbitration_id=int(frame.arbitration_id), data=bytes(frame.data), is_extended_id=False,
                       timestamp=time.time() if timestamp is None else float(timestamp), is_rx=bool(rx))


class FrameLog:
    """Every frame of a session, in order: ``(timestamp, direction, id, data)`` as :class:`can.Message`.

    Thread-safe appends (the chain's watchdog thread logs too). ``len(log)``, iteration, ``log[i]``.
    """

    def __init__(self, messages: Iterable[can.Message] = ()):
        self._lock = threading.Lock()
        self._messages = list(messages)

    # -- recording ---------------------------------------------------------------------------
    def add(self, frame: P.Frame | can.Message, rx: bool, timestamp: float | None = None) -> None:
        """Append ``frame`` (a Frame or can.Message) as received (``rx=True``) or sent."""
        msg = message(frame, getattr(frame, "timestamp", None) if timestamp is None else timestamp, rx)
        with self._lock:
            self._messages.append(msg)

    def append_message(self, msg: can.Message) -> None:
        """Append a python-can message as it is (its own timestamp and direction)."""
        with self._lock:
            self._messages.append(msg)

    # -- inspection --------------------------------------------------------------------------
    def __len__(self):
        return len(self._messages)

    def __iter__(self):
        with self._lock:
            return iter(list(self._messages))

    def __getitem__(self, i):
        return self._messages[i]

    def sent(self) -> list[can.Message]:
        """The frames the host sent, in order."""
        return [m for m in self if not m.is_rx]

    def received(self) -> list[can.Message]:
        """The frames the host received, in order."""
        return [m for m in self if m.is_rx]

    def motion_frames(self, after: float | None = None) -> list[can.Message]:
        """Sent frames that make a module move (SET_MOTION, START_MOTION_ALL, HOME), after time ``after``."""
        return [m for m in self.sent() if P.is_motion(m) and (after is None or m.timestamp > after)]

    def commands(self, after: float | None = None) -> list[can.Message]:
        """Sent frames that are not reads (anything that may move or change a module: RESET, HOME, HALT,
        SET_EXTENDED, SET_MOTION, broadcasts), after time ``after``."""
        return [m for m in self.sent() if not P.is_read(m) and (after is None or m.timestamp > after)]

    def text(self, start: float | None = None) -> str:
        """candump-style lines ``time dir ID#DATA  meaning``; times relative to ``start`` (default the first frame)."""
        msgs = list(self)
        if not msgs:
            return ""
        t0 = msgs[0].timestamp if start is None else start
        return "\n".join(f"{m.timestamp - t0:.6f} {'R' if m.is_rx else 'T'} {m.arbitration_id:03X}#"
                         f"{bytes(m.data).hex().upper()}  {P.describe_frame(m)}" for m in msgs)

    # -- files -------------------------------------------------------------------------------
    def save(self, file: str | os.PathLike) -> None:
        """Write the log as python-can writes the suffix's format (``.log``, ``.asc``, ``.blf``, ``.csv``, ...).

        Written under a temporary name with the same suffix and renamed when complete.
        """
        with atomic_file(os.fspath(file), "wb") as fh:   # the temporary name keeps the suffix
            with can.Logger(fh.name) as writer:
                for m in self:
                    writer.on_message_received(m)

    @classmethod
    def load(cls, file: str | os.PathLike) -> "FrameLog":
        """Read a log written by :meth:`save` (or any file :class:`can.LogReader` reads)."""
        with can.LogReader(os.fspath(file)) as reader:
            return cls(list(reader))

    def replay(self, bus: can.BusABC, speed: float = 1.0, clock: RealClock | VirtualClock | None = None) -> int:
        """Send the host's frames again on ``bus`` with their recorded gaps (divided by ``speed``), timed by
        ``clock`` (default the bus's own clock if it has one, e.g. a SimulatedBus on a VirtualClock, else the
        real clock). Returns the number of frames sent.
        """
        from .clock import REAL
        clock = clock or getattr(bus, "clock", None) or REAL
        sent = self.sent()
        if not sent:
            return 0
        t0, start = sent[0].timestamp, clock.time()
        for m in sent:
            clock.sleep_until(start + (m.timestamp - t0) / float(speed))
            bus.send(can.Message(arbitration_id=m.arbitration_id, data=m.data, is_extended_id=False,
                                 timestamp=clock.time()))
        return len(sent)

    def __repr__(self):
        return f"FrameLog({len(self)} frames: {len(self.sent())} sent, {len(self.received())} received)"
