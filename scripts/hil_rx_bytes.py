#!/usr/bin/env python3
"""Instructions per received byte of a HIL image, from a QEMU -singlestep -d exec,nochain trace (scripts/hil_rt.sh).

hil_rx_bytes.py TRACE TICKS_ADDR: the board's main loop calls dp_hil_ticks once per iteration, so the trace split at
that function's first instruction (TICKS_ADDR, hex, from nm) gives one piece per iteration; the pieces that took a
byte (dp_link_rx_byte) without ending a frame (no dp_cobs_decode, no dp_crc32) are the per-byte cost the step
figures leave out. Prints their count, mean, min and max.
"""
import re
import sys

pat = re.compile(r'\[[0-9a-f]+/([0-9a-f]+)/[0-9a-f]+/[0-9a-f]+\] (\S*)')
entry = int(sys.argv[2], 16)
piece, lens = [], []
with open(sys.argv[1]) as f:
    for line in f:
        m = pat.search(line)
        if not m:
            continue
        pc, sym = int(m.group(1), 16), m.group(2)
        if pc == entry:
            s = set(piece)
            if 'dp_link_rx_byte' in s and 'dp_cobs_decode' not in s and 'dp_crc32' not in s:
                lens.append(len(piece))
            piece = []
        piece.append(sym)
if not lens:
    sys.exit('hil_rx_bytes.py: no byte received in the trace')
print(len(lens), sum(lens) / len(lens), min(lens), max(lens))
