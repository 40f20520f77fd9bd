#!/usr/bin/env python3
"""The bus load of a candump log, with the stuff bits each frame really has.

A classic CAN data frame with an 11-bit identifier and n data bytes is 47 + 8n bits on the
wire before stuffing: SOF, identifier, RTR, IDE, r0, DLC, data, CRC-15, CRC delimiter, ACK
slot and delimiter, EOF and the 3-bit intermission. From SOF to the end of the CRC (34 + 8n
bits) the transmitter inserts a complementary bit after every five equal ones; how many
depends on the identifier, the data and the CRC. This script builds each logged frame's bit
stream (CRC included), stuffs it, and prints per kind of frame: frames per cycle (per SYNC),
bits each (mean and largest), and the share of the bit rate they take at the given cycle.

    tools/can_bus_load.py CANDUMP.log [--cycle-us 1000] [--bitrate 1000000]
        [--from-sync N --to-sync M]   (only the cycles between those SYNCs, e.g. streaming)
"""
import argparse
import re
import sys


def crc15(bits):
    crc = 0
    for b in bits:
        top = ((crc >> 14) & 1) ^ b
        crc = (crc << 1) & 0x7FFF
        if top:
            crc ^= 0x4599
    return [(crc >> (14 - k)) & 1 for k in range(15)]


def frame_bits(ident, data):
    """Bits of a base data frame on the wire, stuff bits included."""
    head = [0] + [(ident >> (10 - k)) & 1 for k in range(11)] + [0, 0, 0]
    head += [(len(data) >> (3 - k)) & 1 for k in range(4)]
    for byte in data:
        head += [(byte >> (7 - k)) & 1 for k in range(8)]
    body = head + crc15(head)
    stuffed, run, last = 0, 0, None
    for b in body:
        if b == last:
            run += 1
        else:
            run, last = 1, b
        if run == 5:
            stuffed += 1
            last, run = 1 - b, 1  # the stuff bit starts the next run
    return len(body) + stuffed + 1 + 2 + 7 + 3, stuffed


def kind(ident):
    for base, name in ((0x180, "TPDO"), (0x200, "RPDO"), (0x580, "SDO answer"),
                       (0x600, "SDO request"), (0x700, "heartbeat")):
        if base < ident <= base + 127:
            return name
    if ident == 0x080:
        return "SYNC"
    if 0x080 < ident <= 0x0FF:
        return "EMCY"
    return "NMT" if ident == 0 else f"0x{ident:03x}"


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("log")
    ap.add_argument("--cycle-us", type=float, default=1000.0)
    ap.add_argument("--bitrate", type=float, default=1e6)
    ap.add_argument("--from-sync", type=int, default=0)
    ap.add_argument("--to-sync", type=int, default=None)
    args = ap.parse_args()
    per_kind = {}
    syncs = 0
    for line in open(args.log):
        m = re.match(r"\(\S+\)\s+\S+\s+([0-9A-Fa-f]{3})#([0-9A-Fa-f]*)$", line.strip())
        if not m:
            continue  # remote, extended and error frames: none in rig's traffic
        ident, data = int(m.group(1), 16), bytes.fromhex(m.group(2))
        if ident == 0x080:
            syncs += 1
        if syncs <= args.from_sync or (args.to_sync is not None and syncs > args.to_sync):
            continue
        bits, stuffed = frame_bits(ident, data)
        k = per_kind.setdefault((kind(ident), len(data)), [0, 0, 0, 0])
        k[0] += 1
        k[1] += bits
        k[2] = max(k[2], bits)
        k[3] += stuffed
    cycles = (args.to_sync if args.to_sync is not None else syncs) - args.from_sync
    if cycles <= 0:
        sys.exit("can_bus_load: no cycle in the range")
    total = 0.0
    print(f"{cycles} cycles of {args.cycle_us:g} us at {args.bitrate / 1e3:g} kbit/s\n")
    print("| frame | bytes | per cycle | bits before stuffing | stuff bits, mean | bits, mean "
          "| bits, largest | bits per cycle |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for (name, n), (count, bits, largest, stuffed) in sorted(per_kind.items(),
                                                             key=lambda kv: -kv[1][1]):
        per_cycle = bits / cycles
        total += per_cycle
        print(f"| {name} | {n} | {count / cycles:.3f} | {47 + 8 * n} | {stuffed / count:.2f} | "
              f"{bits / count:.2f} | {largest} | {per_cycle:.1f} |")
    share = total / (args.bitrate * args.cycle_us * 1e-6)
    print(f"| **total** | | | | | | | **{total:.1f}** |\n")
    print(f"bus load: {total:.1f} bits per cycle = {100 * share:.1f} % of the bit rate")


if __name__ == "__main__":
    main()
