#!/usr/bin/env python3
"""Checks that each named file is a valid PNG of the expected size, by its signature, its
IHDR chunk and the CRC of every chunk. Usage: check_figures.py DIR WIDTH HEIGHT FILE..."""
import os
import struct
import sys
import zlib

folder, width, height, names = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4:]
failures = 0


def problems(path):
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        return "no PNG signature"
    at, chunks = 8, []
    while at < len(data):
        length, kind = struct.unpack(">I4s", data[at:at + 8])
        body = data[at + 8:at + 8 + length]
        (crc,) = struct.unpack(">I", data[at + 8 + length:at + 12 + length])
        if zlib.crc32(kind + body) != crc:
            return f"bad CRC in chunk {kind!r}"
        chunks.append((kind, body))
        at += 12 + length
    if not chunks or chunks[0][0] != b"IHDR" or chunks[-1][0] != b"IEND":
        return "IHDR or IEND missing"
    w, h = struct.unpack(">II", chunks[0][1][:8])
    if (w, h) != (width, height):
        return f"{w}x{h}, expected {width}x{height}"
    return None


for name in names:
    path = os.path.join(folder, name)
    why = problems(path) if os.path.exists(path) else "missing"
    print(f"{'ok  ' if why is None else 'FAIL'} {name}: {why or f'PNG {width}x{height}'}")
    failures += why is not None
print(f"{len(names) - failures} passed, {failures} failed")
sys.exit(1 if failures else 0)
