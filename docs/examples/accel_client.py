#!/usr/bin/env python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""Minimal Python client of accelcald's readings socket (docs/socket-protocol.md).

Connects, checks the HELLO line, optionally asks for a rate, raw values or the
binary format, and prints N readings as "seq t_ns x y z" (corrected, m/s^2),
followed by "raw_x raw_y raw_z" with --raw.

    accel_client.py [--count N] [--rate HZ] [--raw] [--binary] [SOCKET]
"""
import argparse
import json
import socket
import struct
import sys

HEADER = struct.Struct("<2sBBHH")       # magic "AC", version, type, length, reserved
ACCEL = struct.Struct("<Qq3f")          # seq, t_ns, x, y, z
ACCEL_RAW = struct.Struct("<Qq3f3f3hH")  # ... raw x, y, z, counts x, y, z, pad
TYPE_ACCEL, TYPE_ACCEL_RAW, TYPE_TEXT = 1, 2, 3


def json_messages(stream):
    """Yields the JSON objects of a line-mode stream."""
    for line in stream:
        yield json.loads(line)


def binary_messages(stream):
    """Yields binary records as dicts shaped like the JSON objects."""
    while True:
        header = stream.read(HEADER.size)
        if len(header) < HEADER.size:
            return
        magic, version, kind, length, _ = HEADER.unpack(header)
        if magic != b"AC" or version != 1 or length < HEADER.size:
            raise ValueError(f"bad record header {header!r}")
        body = stream.read(length - HEADER.size)
        if kind == TYPE_TEXT:
            yield json.loads(body)
        elif kind in (TYPE_ACCEL, TYPE_ACCEL_RAW):
            seq, t_ns, x, y, z = ACCEL.unpack_from(body)
            message = {"class": "ACCEL", "seq": seq, "t_ns": t_ns, "x": x, "y": y, "z": z}
            if kind == TYPE_ACCEL_RAW:
                fields = ACCEL_RAW.unpack_from(body)
                message.update(raw_x=fields[5], raw_y=fields[6], raw_z=fields[7],
                               counts=list(fields[8:11]))
            yield message
        # Unknown record types are skipped: their length says how far.


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("socket", nargs="?", default="/run/accelcal/readings.sock")
    parser.add_argument("--count", type=int, default=10)
    parser.add_argument("--rate", type=float)
    parser.add_argument("--raw", action="store_true")
    parser.add_argument("--binary", action="store_true")
    args = parser.parse_args()

    sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    sock.connect(args.socket)
    stream = sock.makefile("rb")
    hello = json.loads(stream.readline())
    if hello.get("class") != "HELLO" or hello.get("proto") != 1:
        sys.exit(f"Not an accelcal protocol 1 server: {hello}")
    print(json.dumps(hello))

    watch = {"cmd": "watch"}
    if args.rate:
        watch["rate_hz"] = args.rate
    if args.raw:
        watch["raw"] = True
    if args.binary:
        watch["format"] = "binary"
    printed = 0
    if len(watch) > 1:
        sock.sendall((json.dumps(watch) + "\n").encode())
        # Everything up to the WATCH reply is in the old format; readings
        # before it do not have the new settings yet, so skip them.
        for message in json_messages(stream):
            if message["class"] == "WATCH":
                break

    messages = binary_messages(stream) if args.binary else json_messages(stream)
    for message in messages:
        if printed >= args.count:
            break
        printed += print_message(message, args.raw)
    return 0 if printed == args.count else 1


def print_message(message, raw):
    if message["class"] != "ACCEL":
        print(json.dumps(message), file=sys.stderr)  # DROPPED, CALIBRATION, ERROR...
        return 0
    fields = [message["seq"], message["t_ns"]] + [f"{message[k]:.6f}" for k in "xyz"]
    if raw:
        fields += [f"{message[k]:.6f}" for k in ("raw_x", "raw_y", "raw_z")]
    print(*fields)
    return 1


if __name__ == "__main__":
    sys.exit(main())
