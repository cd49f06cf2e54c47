"""The SCHUNK PowerCube CAN protocol (M5 API): identifiers, commands, parameters, state bits, frame codecs.

Pure functions and constants only (no bus, no clock): every encoder returns a :class:`Frame` (11-bit
identifier and data bytes) and every decoder takes one. The bus layer is python-can
(:mod:`redkin.hardware.chain`); this module does not import it.

Sources (SCHUNK's libm5api as published by ipa320 in ``schunk_modular_robotics``, read with ``git show``):

* identifiers, command and parameter ids: ``schunk_libm5api/src/Device/ProtocolCommands.h``
  (``MSGID_*``, ``CMDID_*``, ``PARID_*``);
* frame layouts: ``schunk_libm5api/src/Device/ProtocolDevice.cpp`` — ``readFloat`` /
  ``readUnsignedLong`` (GET: ``[cmd, par]`` to 0x0C0 + id, ACK ``[cmd, par, value (4 bytes)]`` from
  0x0A0 + id), ``writeFloat`` (``[cmd, par, float32]`` to 0x0E0 + id), ``writeCommand`` (``[cmd]``,
  DLC 1), ``writeAll`` (``[cmd, par]`` to 0x100, no ACK), ``writeFloatShort`` (``[cmd, par, float32,
  int16]``, DLC 8) and ``writeFloatShortReadFloatUnsignedChars`` (the extended ACK ``[cmd, par,
  float32 position, state byte, dio byte]``); values are copied byte by byte out of a C union, i.e.
  little-endian on the x86/ARM hosts the library runs on;
* which command carries which parameter: ``schunk_libm5api/src/Device/Device.cpp`` (``moveRamp``
  sets ``ACT_FRAMPVEL`` and ``ACT_FRAMPACC`` then sends ``MOVE_FRAMP``; ``moveStep`` sends
  ``MOVE_FSTEP`` with an ``unsigned short`` time in ms; ``haltAll``, ``serveWatchdogAll``,
  ``startMotionAll`` broadcast ``[cmd, 0]``; ``charStateToLongState`` maps the extended ACK's state byte);
* state and configuration bits: ``schunk_libm5api/include/schunk_libm5api/m5apiw32.h``
  (``STATEID_MOD_*``, ``CONFIGID_MOD_*``, ``BAUDRATEID_MOD_CAN_*``, ``MAX_MODULES 31``).

Examples
--------
>>> f = move_step(3, 0.5, 10)
>>> hex(f.arbitration_id), f.data.hex(" ")
('0xe3', '0b 10 00 00 00 3f 0a 00')
"""
from __future__ import annotations

import math
import struct
from typing import TYPE_CHECKING, NamedTuple

if TYPE_CHECKING:
    import can

__all__ = ["Frame", "Ack", "Request", "MSGID_ACK", "MSGID_GET", "MSGID_SET", "MSGID_ALL", "MIN_MODULE_ID",
           "MAX_MODULE_ID", "CMD", "MOTION", "MOTION_EXTENDED", "PARAM", "STATE", "SHORT_STATE", "CONFIG",
           "FAULT_BITS", "BITRATES", "MAX_STEP_MS", "check_module_id", "get_param", "set_param_float",
           "set_param_u32", "command", "broadcast", "move_ramp", "move_step", "move_velocity", "move_current",
           "halt_all", "start_motion_all", "watchdog_all", "decode_ack", "ack_float", "ack_u32",
           "decode_extended_ack", "short_state_to_state", "state_to_short_state", "state_names",
           "decode_request", "ack_frame", "describe_frame", "is_motion"]

# -- identifiers (ProtocolCommands.h: MSGID_*) ----------------------------------------------------
#: module -> host acknowledgement: 0x0A0 + module id.
MSGID_ACK = 0x0A0
#: host -> module read request: 0x0C0 + module id.
MSGID_GET = 0x0C0
#: host -> module command / write: 0x0E0 + module id.
MSGID_SET = 0x0E0
#: host -> every module (broadcast, no acknowledgement).
MSGID_ALL = 0x100
#: Module ids are 1..31 (m5apiw32.h ``MAX_MODULES 31``; 0x0E0 + 31 = 0x0FF stays below the broadcast id).
MIN_MODULE_ID, MAX_MODULE_ID = 1, 31

#: Command ids, data byte 0 (ProtocolCommands.h: CMDID_*). SET_EXTENDED / GET_EXTENDED are the
#: library's CMDID_SETPARAM / CMDID_GETPARAM.
CMD = {
    "RESET": 0x00, "HOME": 0x01, "HALT": 0x02, "WATCHDOG": 0x07, "SET_EXTENDED": 0x08, "GET_EXTENDED": 0x0A,
    "SET_MOTION": 0x0B, "START_MOTION_ALL": 0x0F,
}
#: Motion modes, data byte 1 of SET_MOTION (PARID_MOVE_*): the ACK echoes [0x0B, mode].
MOTION = {"FRAMP": 0x04, "FSTEP": 0x06, "FVEL": 0x07, "FCUR": 0x08}
#: The same modes whose ACK also carries position, state byte and digital I/O (PARID_MOVE_*_EXT).
MOTION_EXTENDED = {"FRAMP": 0x0E, "FSTEP": 0x10, "FVEL": 0x11, "FCUR": 0x12}
#: Parameter ids used here, data byte 1 of SET_/GET_EXTENDED (PARID_ACT_*); float32 unless noted.
PARAM = {
    "ACT_STATE": 0x27,      # uint32, read: the STATE bits
    "ACT_CONFIG": 0x39,     # uint32, read/write: the CONFIG bits
    "ACT_FPOS": 0x3C,       # rad, read: actual position
    "ACT_FVEL": 0x41,       # rad/s, read
    "ACT_FMINPOS": 0x45,    # rad, read/write: soft limits
    "ACT_FMAXPOS": 0x46,
    "ACT_FMAXVEL": 0x48,    # rad/s, read/write
    "ACT_FMAXACC": 0x4A,    # rad/s^2, read/write
    "ACT_FRAMPVEL": 0x4F,   # rad/s, write: speed of the next FRAMP
    "ACT_FRAMPACC": 0x50,   # rad/s^2, write
}
#: Parameters that are uint32 words, not float32.
_U32_PARAMS = frozenset({PARAM["ACT_STATE"], PARAM["ACT_CONFIG"]})

#: Module state word bits (m5apiw32.h STATEID_MOD_*), in the 32-bit ACT_STATE word.
STATE = {
    "ERROR": 0x00000001, "HOME_OK": 0x00000002, "HALTED": 0x00000004, "POWERFAULT": 0x00000008,
    "TOW_ERROR": 0x00000010, "COMM_ERROR": 0x00000020, "SWR": 0x00000040, "SW1": 0x00000080,
    "SW2": 0x00000100, "BRAKEACTIVE": 0x00000200, "CURLIMIT": 0x00000400, "MOTION": 0x00000800,
    "RAMP_ACC": 0x00001000, "RAMP_STEADY": 0x00002000, "RAMP_DEC": 0x00004000, "RAMP_END": 0x00008000,
    "INPROGRESS": 0x00010000, "FULLBUFFER": 0x00020000, "POW_VOLT_ERR": 0x00040000,
    "POW_FET_TEMP": 0x00080000, "POW_WDG_TEMP": 0x00100000, "POW_SHORTCUR": 0x00200000,
    "POW_HALLERR": 0x00400000, "POW_INTEGRALERR": 0x00800000, "CPU_OVERLOAD": 0x01000000,
    "BEYOND_HARD": 0x02000000, "BEYOND_SOFT": 0x04000000, "LOGIC_VOLT": 0x08000000,
}
#: The state byte of an extended ACK, bit -> STATE name (Device.cpp ``charStateToLongState``).
SHORT_STATE = {0x01: "ERROR", 0x02: "SWR", 0x04: "SW1", 0x08: "SW2", 0x10: "MOTION", 0x20: "RAMP_END",
               0x40: "INPROGRESS", 0x80: "FULLBUFFER"}
#: Configuration bits used here (m5apiw32.h CONFIGID_MOD_*), in the ACT_CONFIG word.
CONFIG = {"WATCHDOG_ENABLE": 0x01000000, "SYNC_MOTION": 0x08000000}
#: State bits that stop a run: any of them set means the module is not moving as commanded.
FAULT_BITS = (STATE["ERROR"] | STATE["HALTED"] | STATE["POWERFAULT"] | STATE["TOW_ERROR"] | STATE["COMM_ERROR"]
              | STATE["BEYOND_HARD"] | STATE["BEYOND_SOFT"])
#: CAN bitrates of the modules (bit/s), by the module's baud-rate id (m5apiw32.h BAUDRATEID_MOD_CAN_*).
BITRATES = {125_000: 0, 250_000: 1, 500_000: 2, 1_000_000: 3}
#: Largest FSTEP time (ms): the field is 16 bits, sent as a C ``short`` (ProtocolDevice.cpp writeFloatShort),
#: so 1..32767 ms reads the same as signed or unsigned.
MAX_STEP_MS = 32767

_F32 = struct.Struct("<f")
_U32 = struct.Struct("<I")
_F32_I16 = struct.Struct("<fh")
_EXT = struct.Struct("<fBB")


class Frame(NamedTuple):
    """One CAN frame: 11-bit ``arbitration_id`` and up to 8 ``data`` bytes (DLC = ``len(data)``)."""

    arbitration_id: int
    data: bytes


class Ack(NamedTuple):
    """A decoded acknowledgement from module ``module_id``: command byte, parameter byte (or None), the rest."""

    module_id: int
    command: int
    param: int | None
    payload: bytes


class Request(NamedTuple):
    """A decoded host frame: ``kind`` "get", "set" or "all", target module (0 for "all"), command, param, rest."""

    kind: str
    module_id: int
    command: int
    param: int | None
    payload: bytes


def check_module_id(module_id: int) -> int:
    """``module_id`` as an int in 1..31, else ValueError/TypeError naming it.

    Examples
    --------
    >>> check_module_id(3)
    3
    """
    if isinstance(module_id, bool) or not isinstance(module_id, int):
        raise TypeError(f"module id must be an integer 1..31, got {module_id!r}")
    if not MIN_MODULE_ID <= module_id <= MAX_MODULE_ID:
        raise ValueError(f"module id must be in {MIN_MODULE_ID}..{MAX_MODULE_ID}, got {module_id}")
    return module_id


def _f32(value, name) -> bytes:
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite, got {value!r}")
    if abs(v) > 3.4028234663852886e38:
        raise ValueError(f"{name} {v!r} does not fit a float32")
    return _F32.pack(v)


# -- encoders (host -> module) --------------------------------------------------------------------
def get_param(module_id: int, param: int) -> Frame:
    """GET_EXTENDED of ``param``: ``[0x0A, param]`` to 0x0C0 + id (ProtocolDevice.cpp ``readFloat``).

    Examples
    --------
    >>> get_param(3, PARAM["ACT_FPOS"]).data.hex(" ")
    '0a 3c'
    """
    return Frame(MSGID_GET + check_module_id(module_id), bytes((CMD["GET_EXTENDED"], param)))


def set_param_float(module_id: int, param: int, value: float) -> Frame:
    """SET_EXTENDED of a float32 parameter: ``[0x08, param, f32 LE]`` to 0x0E0 + id (``writeFloat``).

    Examples
    --------
    >>> set_param_float(4, PARAM["ACT_FRAMPVEL"], 1.0).data.hex(" ")
    '08 4f 00 00 80 3f'
    """
    return Frame(MSGID_SET + check_module_id(module_id), bytes((CMD["SET_EXTENDED"], param)) + _f32(value, "value"))


def set_param_u32(module_id: int, param: int, value: int) -> Frame:
    """SET_EXTENDED of a uint32 parameter (``ACT_CONFIG``): ``[0x08, param, u32 LE]`` (``writeUnsignedLong``)."""
    v = int(value)
    if not 0 <= v <= 0xFFFFFFFF:
        raise ValueError(f"value must fit 32 bits unsigned, got {value!r}")
    return Frame(MSGID_SET + check_module_id(module_id), bytes((CMD["SET_EXTENDED"], param)) + _U32.pack(v))


def command(module_id: int, name: str) -> Frame:
    """A one-byte command (``"RESET"``, ``"HOME"``, ``"HALT"``) to one module, DLC 1 (``writeCommand``).

    Examples
    --------
    >>> command(6, "HALT")
    Frame(arbitration_id=230, data=b'\\x02')
    """
    if name not in ("RESET", "HOME", "HALT"):
        raise ValueError(f"command must be RESET, HOME or HALT, got {name!r}")
    return Frame(MSGID_SET + check_module_id(module_id), bytes((CMD[name],)))


def broadcast(name: str, param: int = 0) -> Frame:
    """A broadcast ``[cmd, param]`` to 0x100, no ACK (``writeAll``): HALT, RESET, HOME, WATCHDOG, START_MOTION_ALL."""
    if name not in ("RESET", "HOME", "HALT", "WATCHDOG", "START_MOTION_ALL"):
        raise ValueError(f"broadcast command must be RESET, HOME, HALT, WATCHDOG or START_MOTION_ALL, got {name!r}")
    return Frame(MSGID_ALL, bytes((CMD[name], param)))


def halt_all() -> Frame:
    """HALT to every module: ``100#0200`` (Device.cpp ``haltAll``)."""
    return broadcast("HALT")


def start_motion_all() -> Frame:
    """Start the buffered motions of every module in sync-motion mode: ``100#0F00`` (``startMotionAll``)."""
    return broadcast("START_MOTION_ALL")


def watchdog_all() -> Frame:
    """Serve the watchdog of every module: ``100#0700`` (``serveWatchdogAll``)."""
    return broadcast("WATCHDOG")


def move_ramp(module_id: int, position: float, extended: bool = False) -> Frame:
    """FRAMP to ``position`` (rad) at the ramp speed/acceleration set before: ``[0x0B, 0x04, f32]`` (``moveRamp``)."""
    mode = (MOTION_EXTENDED if extended else MOTION)["FRAMP"]
    return Frame(MSGID_SET + check_module_id(module_id),
                 bytes((CMD["SET_MOTION"], mode)) + _f32(position, "position"))


def move_step(module_id: int, position: float, time_ms: int, extended: bool = True) -> Frame:
    """FSTEP: reach ``position`` (rad) in ``time_ms`` ms: ``[0x0B, 0x10 (0x06 plain), f32, int16 ms]``, DLC 8.

    ``time_ms`` is an integer 1..32767 (``moveStep``/``moveStepExtended``, ``writeFloatShort``).
    The extended form's ACK carries the module's position at the command, its state byte and I/O.

    Examples
    --------
    >>> move_step(5, -1.0, 20, extended=False).data.hex(" ")
    '0b 06 00 00 80 bf 14 00'
    """
    if isinstance(time_ms, bool) or int(time_ms) != time_ms or not 1 <= time_ms <= MAX_STEP_MS:
        raise ValueError(f"step time must be an integer 1..{MAX_STEP_MS} ms, got {time_ms!r}")
    mode = (MOTION_EXTENDED if extended else MOTION)["FSTEP"]
    return Frame(MSGID_SET + check_module_id(module_id),
                 bytes((CMD["SET_MOTION"], mode)) + _f32(position, "position") + struct.pack("<h", int(time_ms)))


def move_velocity(module_id: int, velocity: float, extended: bool = False) -> Frame:
    """FVEL at ``velocity`` (rad/s): ``[0x0B, 0x07 (0x11 extended), f32]`` (``moveVel``)."""
    mode = (MOTION_EXTENDED if extended else MOTION)["FVEL"]
    return Frame(MSGID_SET + check_module_id(module_id),
                 bytes((CMD["SET_MOTION"], mode)) + _f32(velocity, "velocity"))


def move_current(module_id: int, current: float, extended: bool = False) -> Frame:
    """FCUR at ``current`` (A): ``[0x0B, 0x08 (0x12 extended), f32]`` (``moveCur``)."""
    mode = (MOTION_EXTENDED if extended else MOTION)["FCUR"]
    return Frame(MSGID_SET + check_module_id(module_id),
                 bytes((CMD["SET_MOTION"], mode)) + _f32(current, "current"))


# -- decoders (module -> host) --------------------------------------------------------------------
def decode_ack(frame: Frame | can.Message) -> Ack:
    """An ACK frame (0x0A0 + id) as :class:`Ack`; ValueError for any other id or an empty frame.

    Examples
    --------
    >>> decode_ack(Frame(0x0A3, bytes.fromhex("0a3c0000803f")))
    Ack(module_id=3, command=10, param=60, payload=b'\\x00\\x00\\x80?')
    """
    fid, data = _id_data(frame)
    mid = fid - MSGID_ACK
    if not MIN_MODULE_ID <= mid <= MAX_MODULE_ID:
        raise ValueError(f"frame id 0x{fid:03X} is not an ACK (0x0A1..0x0BF)")
    if not data:
        raise ValueError(f"ACK from module {mid} has no data")
    return Ack(mid, data[0], data[1] if len(data) > 1 else None, bytes(data[2:]))


def ack_float(ack: Ack) -> float:
    """The float32 value of a GET ACK (bytes 2-5), as Python float (ProtocolDevice.cpp ``readFloat``).

    Examples
    --------
    >>> ack_float(decode_ack(Frame(0x0A3, bytes.fromhex("0a3c0000c03f"))))
    1.5
    """
    if len(ack.payload) < 4:
        raise ValueError(f"ACK from module {ack.module_id} has {len(ack.payload)} value bytes, expected 4")
    return _F32.unpack_from(ack.payload)[0]


def ack_u32(ack: Ack) -> int:
    """The uint32 value of a GET ACK (bytes 2-5) (``readUnsignedLong``): an ACT_STATE or ACT_CONFIG word."""
    if len(ack.payload) < 4:
        raise ValueError(f"ACK from module {ack.module_id} has {len(ack.payload)} value bytes, expected 4")
    return _U32.unpack_from(ack.payload)[0]


def decode_extended_ack(ack: Ack) -> tuple[float, int, int]:
    """``(position rad, state word, dio byte)`` of an extended motion ACK (``[0x0B, mode, f32, state, dio]``).

    The state byte is widened to the 32-bit STATE word as ``charStateToLongState`` does.

    Examples
    --------
    >>> p, s, d = decode_extended_ack(decode_ack(Frame(0x0A4, bytes.fromhex("0b100000003f1100"))))
    >>> p, state_names(s), d
    (0.5, ('ERROR', 'MOTION'), 0)
    """
    if len(ack.payload) < 6:
        raise ValueError(f"extended ACK from module {ack.module_id} has {len(ack.payload)} bytes after the "
                         f"command, expected 6")
    pos, st, dio = _EXT.unpack_from(ack.payload)
    return pos, short_state_to_state(st), dio


def short_state_to_state(byte: int) -> int:
    """The 32-bit STATE word of an extended ACK's state byte (Device.cpp ``charStateToLongState``).

    Examples
    --------
    >>> hex(short_state_to_state(0x21))
    '0x8001'
    """
    out = 0
    for bit, name in SHORT_STATE.items():
        if byte & bit:
            out |= STATE[name]
    return out


def state_to_short_state(state: int) -> int:
    """The inverse of :func:`short_state_to_state` on the bits the byte carries (what a module sends)."""
    return sum(bit for bit, name in SHORT_STATE.items() if state & STATE[name])


def state_names(state: int) -> tuple:
    """The names of the STATE bits set in ``state``, lowest bit first.

    Examples
    --------
    >>> state_names(0x0803)
    ('ERROR', 'HOME_OK', 'MOTION')
    """
    return tuple(name for name, bit in STATE.items() if state & bit)


def is_motion(frame: Frame | can.Message) -> bool:
    """True for a frame that makes a module move: SET_MOTION to a module, START_MOTION_ALL or HOME."""
    fid, data = _id_data(frame)
    if not data:
        return False
    if MSGID_SET + MIN_MODULE_ID <= fid <= MSGID_SET + MAX_MODULE_ID:
        return data[0] in (CMD["SET_MOTION"], CMD["HOME"])
    return fid == MSGID_ALL and data[0] in (CMD["START_MOTION_ALL"], CMD["HOME"])


def is_read(frame) -> bool:
    """True for a frame that only reads (a GET to a module): it neither moves nor changes a module.

    Every other frame the host sends (RESET, HOME, HALT, SET_EXTENDED, SET_MOTION, broadcasts) may.
    """
    fid, data = _id_data(frame)
    return MSGID_GET + MIN_MODULE_ID <= fid <= MSGID_GET + MAX_MODULE_ID and bool(data) and \
        data[0] == CMD["GET_EXTENDED"]


# -- the module side (what a module reads and answers; used by the simulated module) --------------
def decode_request(frame: Frame | can.Message) -> Request:
    """A host frame (GET 0x0C0 + id, SET 0x0E0 + id, broadcast 0x100) as :class:`Request`.

    Examples
    --------
    >>> decode_request(Frame(0x0E5, bytes.fromhex("0b060000803f0a00")))
    Request(kind='set', module_id=5, command=11, param=6, payload=b'\\x00\\x00\\x80?\\n\\x00')
    """
    fid, data = _id_data(frame)
    if not data:
        raise ValueError(f"frame 0x{fid:03X} has no data")
    if fid == MSGID_ALL:
        kind, mid = "all", 0
    elif MSGID_GET + MIN_MODULE_ID <= fid <= MSGID_GET + MAX_MODULE_ID:
        kind, mid = "get", fid - MSGID_GET
    elif MSGID_SET + MIN_MODULE_ID <= fid <= MSGID_SET + MAX_MODULE_ID:
        kind, mid = "set", fid - MSGID_SET
    else:
        raise ValueError(f"frame id 0x{fid:03X} is not a PowerCube host frame")
    return Request(kind, mid, data[0], data[1] if len(data) > 1 else None, bytes(data[2:]))


def ack_frame(module_id: int, data: bytes) -> Frame:
    """An ACK with ``data`` from ``module_id`` (0x0A0 + id)."""
    return Frame(MSGID_ACK + check_module_id(module_id), bytes(data))


def describe_frame(frame: Frame | can.Message) -> str:
    """One line of what a PowerCube frame means, e.g. ``FSTEP_EXT m5 pos=0.5 rad t=10 ms``.

    Examples
    --------
    >>> describe_frame(move_step(5, 0.5, 10))
    'SET m5 SET_MOTION FSTEP_EXT pos=0.5 rad t=10 ms'
    >>> describe_frame(halt_all())
    'ALL HALT'
    """
    fid, data = _id_data(frame)
    cmds = {v: k for k, v in CMD.items()}
    modes = {v: k for k, v in MOTION.items()} | {v: k + "_EXT" for k, v in MOTION_EXTENDED.items()}
    params = {v: k for k, v in PARAM.items()}
    try:
        if MSGID_ACK < fid <= MSGID_ACK + MAX_MODULE_ID:
            a = decode_ack(frame)
            head = f"ACK m{a.module_id} {cmds.get(a.command, hex(a.command))}"
            if a.command == CMD["SET_MOTION"] and a.param in MOTION_EXTENDED.values():
                p, s, _ = decode_extended_ack(a)
                return f"{head} {modes[a.param]} pos={p:.9g} rad state={'|'.join(state_names(s)) or '0'}"  # type: ignore[index]
            if a.command == CMD["GET_EXTENDED"] and a.param in params and len(a.payload) >= 4:
                if a.param in _U32_PARAMS:
                    v = ack_u32(a)
                    text = "|".join(state_names(v)) if a.param == PARAM["ACT_STATE"] else f"0x{v:08X}"
                    return f"{head} {params[a.param]}={text or '0'}"
                return f"{head} {params[a.param]}={ack_float(a):.9g}"
            return head + ("" if a.param is None else f" {params.get(a.param, modes.get(a.param, hex(a.param)))}")
        r = decode_request(frame)
    except (ValueError, KeyError, struct.error):
        return f"0x{fid:03X} {bytes(data).hex()}"
    head = f"{r.kind.upper()} {'' if r.kind == 'all' else f'm{r.module_id} '}{cmds.get(r.command, hex(r.command))}"
    if r.command == CMD["SET_MOTION"] and r.param in modes and len(r.payload) >= 4:
        v = _F32.unpack_from(r.payload)[0]
        unit = {"FRAMP": "pos", "FSTEP": "pos", "FVEL": "vel", "FCUR": "cur"}[modes[r.param].replace("_EXT", "")]
        tail = f" t={struct.unpack_from('<h', r.payload, 4)[0]} ms" if len(r.payload) >= 6 else ""
        return f"{head} {modes[r.param]} {unit}={v:.9g}{' rad' if unit == 'pos' else ''}{tail}"
    if r.command in (CMD["SET_EXTENDED"], CMD["GET_EXTENDED"]) and r.param is not None:
        name = params.get(r.param, hex(r.param))
        if r.command == CMD["SET_EXTENDED"] and len(r.payload) >= 4:
            val = f"0x{_U32.unpack_from(r.payload)[0]:08X}" if r.param in _U32_PARAMS else \
                f"{_F32.unpack_from(r.payload)[0]:.9g}"
            return f"{head} {name}={val}"
        return f"{head} {name}"
    return head.rstrip()


def _id_data(frame):
    return int(frame.arbitration_id), bytes(frame.data)
