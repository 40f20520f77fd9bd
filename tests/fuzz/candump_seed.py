#!/usr/bin/env python3
"""Turns a candump log (candump -L format: "(time) vcan0 181#0700...") into a seed for
fuzz_can_master (tests/fuzz/fuzz_can_master.cpp): every SYNC becomes one bus cycle of the
harness (op 0), every frame a drive sent (EMCY, TPDO, SDO answer, heartbeat of nodes 1 to
127) an injected frame (op 8, raw identifier), the master's own frames are left out (the
harness's master sends its own). --around-emcy keeps only the frames from just before the
first EMCY on, after 48 cycles of the harness's own bring-up (so they reach an OPERATIONAL
master), for the fault cases. Usage: candump_seed.py LOG OUT [--max-bytes N] [--around-emcy]"""
import argparse
import re

LINE = re.compile(r"^\(\S+\)\s+\S+\s+([0-9A-Fa-f]+)#([0-9A-Fa-f]*)$")


def drive_frame(cob):
    function, node = cob & 0x780, cob & 0x7F
    return node != 0 and function in (0x080, 0x180, 0x580, 0x700)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("log")
    parser.add_argument("out")
    parser.add_argument("--max-bytes", type=int, default=1024)
    parser.add_argument("--around-emcy", action="store_true")
    args = parser.parse_args()
    ops = []  # one bytes object per op
    first_emcy = None
    with open(args.log) as log:
        for line in log:
            m = LINE.match(line.strip())
            if not m:
                continue
            cob, data = int(m.group(1), 16), bytes.fromhex(m.group(2))
            if cob == 0x080:
                ops.append(bytes([0x00]))
            elif drive_frame(cob) and len(data) <= 8:
                if first_emcy is None and cob & 0x780 == 0x080:
                    first_emcy = len(ops)
                ops.append(bytes([0x08, 0x00, cob & 0xFF, cob >> 8, 0x00, len(data)]) + data)
    if args.around_emcy and first_emcy is not None:
        ops = ops[max(0, first_emcy - 20):]
    out = bytes([7] * 6) if args.around_emcy else b""
    for op in ops:
        if len(out) + len(op) > args.max_bytes:
            break
        out += op
    with open(args.out, "wb") as f:
        f.write(out)


if __name__ == "__main__":
    main()
