#!/usr/bin/env python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""Writes a large accelcal-capture/1 file for the memory benchmark of
`calib-wizard fit` and `check` (docs/benchmarks.md, "## capture: large
inputs").  Not a test: nothing in the suites runs it.

    make_large_capture.py --poses 1000000 OUT.json       # a million poses
    make_large_capture.py --bytes 64MiB OUT.json         # up to the 64 MiB input cap

Each pose is one of the 18-pose design's directions on a sensor with a small
offset and scale error, `--samples` samples of noisy counts; the poses cycle
through the design, so every orientation repeats.
"""
import argparse
import math
import random
import sys

SCALE = 9.80665 / 16384
DESIGN = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1),
          (1, 1, 0), (-1, 1, 0), (0, 1, 1), (0, -1, 1), (1, 0, 1), (-1, 0, 1),
          (1, 1, 1), (-1, 1, 1), (1, -1, 1), (1, 1, -1), (-1, -1, 1), (-1, 1, -1)]


def size(text):
    units = {"KiB": 1 << 10, "MiB": 1 << 20, "GiB": 1 << 30}
    for suffix, factor in units.items():
        if text.endswith(suffix):
            return int(float(text[:-len(suffix)]) * factor)
    return int(text)


def pose_text(index, samples, rng):
    d = DESIGN[index % len(DESIGN)]
    norm = math.sqrt(sum(c * c for c in d))
    counts = [16384 * 1.01 * c / norm + o for c, o in zip(d, (120, -80, 200))]
    rows = ",".join("[%d,%d,%d]" % tuple(round(c + rng.gauss(0, 4)) for c in counts)
                    for _ in range(samples))
    return '{"label":"p%d","samples":[%s]}' % (index + 1, rows)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out")
    parser.add_argument("--poses", type=int, help="this many poses")
    parser.add_argument("--bytes", type=size, help="poses until the file is this large")
    parser.add_argument("--samples", type=int, default=1, help="samples per pose (1)")
    parser.add_argument("--seed", type=int, default=26)
    args = parser.parse_args()
    if (args.poses is None) == (args.bytes is None):
        parser.error("give --poses or --bytes")
    rng = random.Random(args.seed)
    head = '{"format":"accelcal-capture/1","scale":%.9g,"g":9.80665,"rate_hz":50,"poses":[' % SCALE
    tail = "]}\n"
    written = len(head) + len(tail)
    with open(args.out, "w") as out:
        out.write(head)
        index = 0
        while True:
            if args.poses is not None and index >= args.poses:
                break
            text = ("," if index else "") + pose_text(index, args.samples, rng)
            if args.bytes is not None and written + len(text) > args.bytes:
                break
            out.write(text)
            written += len(text)
            index += 1
        out.write(tail)
    print(f"{args.out}: {index} poses, {written} bytes", file=sys.stderr)


if __name__ == "__main__":
    main()
