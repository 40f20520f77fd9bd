#!/usr/bin/env python3
"""Rewrites a version 2 taught-data file (rig-plan's output) as version 1, for the seed corpus
of fuzz_taught_data: the same header with version 1, its version 2 fields (stop_samples,
block_samples, bytes 24 to 31) zero and its CRC over bytes 0 to 187 redone, the block CRCs
taken out, and the trailer over the whole 192-byte header and the samples
(docs/taught-data-format.md). Usage: td_v1_seed.py IN.rtd OUT.rtd"""
import struct
import sys
import zlib

HEADER = 192


def main():
    data = open(sys.argv[1], "rb").read()
    header = bytearray(data[:HEADER])
    version, _, joints = struct.unpack_from("<HHH", header, 8)
    samples, _, block = struct.unpack_from("<III", header, 20)
    if version != 2:
        sys.exit("td_v1_seed: not a version 2 file")
    struct.pack_into("<H", header, 8, 1)
    header[24:32] = bytes(8)
    struct.pack_into("<I", header, 188, zlib.crc32(bytes(header[:188])))
    body, at, size = b"", HEADER, 8 * joints
    for first in range(0, samples, block):
        n = min(block, samples - first)
        body += data[at:at + n * size]
        at += n * size + 4  # the block's CRC
    trailer = struct.pack("<I", zlib.crc32(bytes(header) + body))
    open(sys.argv[2], "wb").write(bytes(header) + body + trailer)


if __name__ == "__main__":
    main()
