#!/usr/bin/env python3
"""Writes the hand-made seeds of the program-driven fuzz targets: corpus/can_master/* (the ops
of fuzz_can_master.cpp) and corpus/link/* (the ops of fuzz_link.cpp), each a real scenario
(bring-up and streaming, a drive cut off, bus-off, a stall; a plan uploaded and played,
stopped, held, damaged; link frames on the wire as rig-link sends them). The candump seeds
come from candump_seed.py. Usage: program_seeds.py [CORPUS_DIR]"""
import os
import struct
import sys
import zlib

# fuzz_can_master ops (byte % 16): 0-6 one bus cycle, 7 eight of them, 8 a frame, 9 a stall,
# 10 cut/uncut a drive, 11 shut down, 12 reset, 13 a command, 14 no command, 15 power on again.
UP = bytes([7] * 6)  # 48 cycles: both axes OPERATIONAL by cycle 40


def frame(cob, data=b"", flags=0):
    return bytes([8, 0x00, cob & 0xFF, cob >> 8, flags, len(data)]) + data


def position(rad):
    return bytes([3]) + struct.pack("<h", round(rad * 1e4))


CAN = {
    "stream_and_shut_down": UP + bytes([13]) + position(0.01) + position(0.12) + bytes([7] * 4)
    + bytes([11]) + bytes([7] * 4),
    "drive_cut": UP + bytes([10]) + bytes([7] * 3) + bytes([10, 12]) + UP,
    "bus_off": UP + frame(0x01, flags=4) + bytes([7, 7]) + frame(0x10, flags=4) + bytes([12]) + UP,
    "nan_command": UP + bytes([13, 0, 1]) + bytes([7, 7]),
    "stall": UP + bytes([9]) + struct.pack("<H", 10000) + bytes([7, 7, 12]) + UP,
    "reboot": UP + bytes([15]) + bytes([7, 7, 12]) + UP,
    "emcy": UP + frame(0x081, bytes([0x10, 0x32, 0x01, 0, 0, 0, 0, 0])) + bytes([7, 12]) + UP,
}

# fuzz_link ops (byte % 8): 0 raw bytes (next byte % 64 + 1 of them), 1 a command frame,
# 2 the same with a byte damaged, 3 the plan uploaded (op & 0x80: a byte of it changed),
# 4 arm and start, 5-7 ticks (next byte % 64 + 1). Command types by index into its table.
STATUS, ARM, START, STOP, HOLD, RESUME, RESET, OVERRIDE, TELEMETRY = range(9)


def command(index, payload=b""):
    return bytes([1, index, len(payload)]) + payload


def ticks(n):
    out = b""
    while n > 0:
        out += bytes([5, min(n, 64) - 1])
        n -= 64
    return out


UPLOAD = bytes([3, 0, 0, 0, 0])


def cobs(raw):
    out, block = bytearray(), bytearray()
    for b in raw:
        if b == 0:
            out += bytes([len(block) + 1]) + block
            block = bytearray()
        else:
            block.append(b)
            if len(block) == 254:
                out += bytes([255]) + block
                block = bytearray()
    out += bytes([len(block) + 1]) + block
    return bytes(out)


def wire(type_, sequence, payload=b""):
    """A frame as rig-link sends it (docs/serial-link.md): 0x00, COBS(raw), 0x00."""
    raw = struct.pack("<BBIH", 1, type_, sequence, len(payload)) + payload
    raw += struct.pack("<I", zlib.crc32(raw))
    return b"\x00" + cobs(raw) + b"\x00"


def raw(data):
    out = b""
    for at in range(0, len(data), 64):
        piece = data[at:at + 64]
        out += bytes([0, len(piece) - 1]) + piece
    return out


LINK = {
    "play": UPLOAD + bytes([4]) + ticks(260) + command(STATUS),
    "play_stop_reset": UPLOAD + bytes([4]) + ticks(60) + command(STOP) + ticks(200) + command(RESET),
    "hold_override_resume": command(TELEMETRY, b"\x01") + UPLOAD + bytes([4]) + ticks(40)
    + command(HOLD) + ticks(40) + command(OVERRIDE, struct.pack("<H", 5000)) + command(RESUME)
    + ticks(250),
    "damaged_plan": bytes([0x83, 200, 0, 0, 0, 0x01]) + bytes([4]) + ticks(5),
    "wire_frames": raw(wire(0x01, 0) + wire(0x09, 1, b"\x01") + wire(0x02, 2)
                       + wire(0x10, 3, struct.pack("<I", 4800)) + wire(0x0A, 4))
    + ticks(5),
    "garbage_then_status": raw(bytes(range(1, 60)) + b"\x00\x00") + raw(wire(0x01, 7)),
}


def main():
    top = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "corpus")
    for target, seeds in (("can_master", CAN), ("link", LINK)):
        os.makedirs(os.path.join(top, target), exist_ok=True)
        for name, data in seeds.items():
            with open(os.path.join(top, target, name), "wb") as f:
                f.write(data)


if __name__ == "__main__":
    main()
