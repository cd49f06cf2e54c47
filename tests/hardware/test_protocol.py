"""Every encoder and decoder of redkin.hardware.protocol against frames typed out by hand from the
protocol description (libm5api ProtocolCommands.h / ProtocolDevice.cpp / Device.cpp, m5apiw32.h;
docs/hardware.md): ids 0x0C0/0x0E0/0x0A0 + module id, 0x100 broadcast; float32 little-endian
(1.0 = 3F800000 -> 00 00 80 3F); FSTEP = [0x0B, mode, float32, int16 ms]."""
import math

import pytest

from redkin.hardware import protocol as P


def frame(id_, hexdata):
    return P.Frame(id_, bytes.fromhex(hexdata))


@pytest.mark.parametrize("made, want", [
    (lambda: P.get_param(3, 0x3C), frame(0x0C3, "0a3c")),                        # GET ACT_FPOS
    (lambda: P.get_param(31, 0x27), frame(0x0DF, "0a27")),                       # GET ACT_STATE, id 31
    (lambda: P.get_param(1, 0x45), frame(0x0C1, "0a45")),                        # FMINPOS
    (lambda: P.set_param_float(6, 0x48, 2.0), frame(0x0E6, "08480000" "0040")),  # SET FMAXVEL 2.0
    (lambda: P.set_param_float(4, 0x4F, 0.25), frame(0x0E4, "084f0000803e")),    # FRAMPVEL 0.25
    (lambda: P.set_param_float(4, 0x50, -2.5), frame(0x0E4, "08500000 20c0".replace(" ", ""))),
    (lambda: P.set_param_u32(3, 0x39, 0x09000000), frame(0x0E3, "083900000009")),  # ACT_CONFIG sync|wdg
    (lambda: P.command(4, "RESET"), frame(0x0E4, "00")),
    (lambda: P.command(4, "HOME"), frame(0x0E4, "01")),
    (lambda: P.command(5, "HALT"), frame(0x0E5, "02")),
    (lambda: P.halt_all(), frame(0x100, "0200")),
    (lambda: P.watchdog_all(), frame(0x100, "0700")),
    (lambda: P.start_motion_all(), frame(0x100, "0f00")),
    (lambda: P.broadcast("RESET"), frame(0x100, "0000")),
    (lambda: P.move_ramp(3, -1.0), frame(0x0E3, "0b04000080bf")),                # FRAMP -1.0
    (lambda: P.move_ramp(3, -1.0, extended=True), frame(0x0E3, "0b0e000080bf")),
    (lambda: P.move_step(5, 1.0, 10), frame(0x0E5, "0b100000803f0a00")),         # FSTEP_EXT 1.0, 10 ms
    (lambda: P.move_step(5, 1.0, 1000, extended=False), frame(0x0E5, "0b060000803fe803")),
    (lambda: P.move_step(5, 0.5, 32767), frame(0x0E5, "0b100000003fff7f")),
    (lambda: P.move_velocity(3, 0.25), frame(0x0E3, "0b070000803e")),            # FVEL
    (lambda: P.move_velocity(3, 0.25, extended=True), frame(0x0E3, "0b110000803e")),
    (lambda: P.move_current(3, 1.5), frame(0x0E3, "0b080000c03f")),              # FCUR
    (lambda: P.move_current(3, 1.5, extended=True), frame(0x0E3, "0b120000c03f")),
    (lambda: P.ack_frame(7, b"\x02"), frame(0x0A7, "02")),
])
def test_encoders_match_hand_written_frames(made, want):
    got = made()
    assert got.arbitration_id == want.arbitration_id and got.data == want.data


def test_ids_commands_parameters_bits_are_the_documented_numbers():
    assert (P.MSGID_GET, P.MSGID_SET, P.MSGID_ACK, P.MSGID_ALL) == (0x0C0, 0x0E0, 0x0A0, 0x100)
    assert P.CMD == {"RESET": 0x00, "HOME": 0x01, "HALT": 0x02, "WATCHDOG": 0x07, "SET_EXTENDED": 0x08,
                     "GET_EXTENDED": 0x0A, "SET_MOTION": 0x0B, "START_MOTION_ALL": 0x0F}
    assert P.MOTION == {"FRAMP": 0x04, "FSTEP": 0x06, "FVEL": 0x07, "FCUR": 0x08}
    assert P.MOTION_EXTENDED == {"FRAMP": 0x0E, "FSTEP": 0x10, "FVEL": 0x11, "FCUR": 0x12}
    R = P.PARAM
    assert (R["ACT_STATE"], R["ACT_FPOS"], R["ACT_FMINPOS"], R["ACT_FMAXPOS"], R["ACT_FMAXVEL"],
            R["ACT_FMAXACC"]) == (0x27, 0x3C, 0x45, 0x46, 0x48, 0x4A)
    S = P.STATE
    assert (S["ERROR"], S["HOME_OK"], S["HALTED"], S["POWERFAULT"], S["TOW_ERROR"], S["COMM_ERROR"], S["MOTION"],
            S["RAMP_END"], S["BEYOND_SOFT"]) == (1, 2, 4, 8, 0x10, 0x20, 0x800, 0x8000, 0x4000000)
    assert P.CONFIG == {"WATCHDOG_ENABLE": 0x01000000, "SYNC_MOTION": 0x08000000}
    assert sorted(P.BITRATES) == [125_000, 250_000, 500_000, 1_000_000]


def test_decode_get_acks():
    a = P.decode_ack(frame(0x0A5, "0a2703080000"))               # ACT_STATE = 0x00000803
    assert (a.module_id, a.command, a.param) == (5, 0x0A, 0x27)
    assert P.ack_u32(a) == 0x803 and P.state_names(P.ack_u32(a)) == ("ERROR", "HOME_OK", "MOTION")
    assert P.ack_float(P.decode_ack(frame(0x0A3, "0a3c0000c03f"))) == 1.5
    assert P.ack_float(P.decode_ack(frame(0x0A3, "0a460000" "20c0"))) == -2.5
    assert P.decode_ack(frame(0x0A4, "01")) == P.Ack(4, 0x01, None, b"")   # HOME ack, DLC 1


def test_decode_extended_motion_ack():
    pos, state, dio = P.decode_extended_ack(P.decode_ack(frame(0x0A6, "0b10000080bf2105")))
    assert pos == -1.0 and dio == 5
    assert state == P.STATE["ERROR"] | P.STATE["RAMP_END"] == 0x8001      # byte 0x21: bits 0 and 5
    assert P.short_state_to_state(0x90) == P.STATE["MOTION"] | P.STATE["FULLBUFFER"] == 0x20800
    assert P.short_state_to_state(0x0E) == 0x1C0                            # SWR, SW1, SW2
    assert P.state_to_short_state(0x8001 | P.STATE["HOME_OK"]) == 0x21     # HOME_OK has no bit in the byte


def test_decode_requests():
    assert P.decode_request(frame(0x0C7, "0a46")) == P.Request("get", 7, 0x0A, 0x46, b"")
    assert P.decode_request(frame(0x100, "0200")) == P.Request("all", 0, 0x02, 0x00, b"")
    r = P.decode_request(frame(0x0E5, "0b100000803f0a00"))
    assert (r.kind, r.module_id, r.command, r.param, r.payload) == ("set", 5, 0x0B, 0x10, bytes.fromhex("0000803f0a00"))


def test_motion_frames_are_recognised():
    assert P.is_motion(frame(0x0E5, "0b100000803f0a00")) and P.is_motion(frame(0x100, "0f00"))
    assert P.is_motion(frame(0x0E5, "01"))                                  # HOME moves
    assert not P.is_motion(frame(0x100, "0200")) and not P.is_motion(frame(0x0E5, "02"))
    assert not P.is_motion(frame(0x0C5, "0a3c")) and not P.is_motion(frame(0x100, "0700"))


def test_describe_frame():
    assert P.describe_frame(frame(0x0E5, "0b100000803f0a00")) == "SET m5 SET_MOTION FSTEP_EXT pos=1 rad t=10 ms"
    assert P.describe_frame(frame(0x0A5, "0a2703080000")) == "ACK m5 GET_EXTENDED ACT_STATE=ERROR|HOME_OK|MOTION"
    assert P.describe_frame(frame(0x123, "00")) == "0x123 00"


@pytest.mark.parametrize("bad", [0, 32, -1, 100])
def test_module_ids_outside_1_to_31_are_refused(bad):
    with pytest.raises(ValueError, match="module id must be in 1..31"):
        P.get_param(bad, 0x3C)
    with pytest.raises(ValueError):
        P.move_step(bad, 0.0, 10)


@pytest.mark.parametrize("bad", [True, 3.0, "3", None])
def test_module_ids_must_be_integers(bad):
    with pytest.raises(TypeError, match="module id"):
        P.command(bad, "HALT")


@pytest.mark.parametrize("ms", [0, 32768, 1.5, -10, True])
def test_step_time_must_fit_the_int16_ms_field(ms):
    with pytest.raises(ValueError, match="step time"):
        P.move_step(3, 0.0, ms)


@pytest.mark.parametrize("v", [math.nan, math.inf, 1e39])
def test_non_float32_values_are_refused(v):
    with pytest.raises(ValueError, match="position"):
        P.move_step(3, v, 10)


@pytest.mark.parametrize("id_, data", [(0x0A0, "0a3c"), (0x0C3, "0a3c"), (0x0A3, "")])
def test_decode_ack_refuses_what_is_not_an_ack(id_, data):
    with pytest.raises(ValueError):
        P.decode_ack(frame(id_, data))


def test_short_payloads_are_refused():
    with pytest.raises(ValueError, match="4"):
        P.ack_float(P.decode_ack(frame(0x0A3, "0a3c0000")))
    with pytest.raises(ValueError, match="6"):
        P.decode_extended_ack(P.decode_ack(frame(0x0A3, "0b100000803f")))
