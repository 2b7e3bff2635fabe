# SPDX-License-Identifier: LGPL-2.1-or-later
"""Buffered capture straight through the IIO sysfs and character device ABI,
without libiio: the reference the daemon's behaviour is compared to."""
import os
import select
import struct
import time
from pathlib import Path

from chip import write_attr

# accel x, y, z, anglvel x, y, z (be:s16), 4 bytes pad, timestamp (le:s64).
# All six: a subset (say accel + anglvel_x) makes the IIO core demux from the
# driver's accel+gyro scan, and Linux 6.1 then copies the timestamp from the
# wrong offset (seen here: bytes 8..15 of the 24-byte scan).
SAMPLE = struct.Struct(">hhhhhh")
TIMESTAMP = struct.Struct("<q")
RECORD_SIZE = 24
TIMESTAMP_OFFSET = 16
CHANNELS = ("accel_x", "accel_y", "accel_z", "anglvel_x", "anglvel_y", "anglvel_z", "timestamp")


class Buffer:
    """Enable the driver's buffer with accel xyz + gyro xyz + timestamp."""

    def __init__(self, device: Path, length: int = 256):
        self.device = device
        self.length = length
        self.fd = -1

    def __enter__(self):
        scan = self.device / "scan_elements"
        for channel in CHANNELS:
            write_attr(scan / f"in_{channel}_en", 1)
        write_attr(self.device / "buffer" / "length", self.length)
        write_attr(self.device / "buffer" / "enable", 1)
        self.fd = os.open(f"/dev/{self.device.name}", os.O_RDONLY | os.O_NONBLOCK)
        return self

    def __exit__(self, *exc):
        write_attr(self.device / "buffer" / "enable", 0)
        os.close(self.fd)
        scan = self.device / "scan_elements"
        for channel in CHANNELS:
            write_attr(scan / f"in_{channel}_en", 0)

    def read(self, count: int, deadline_s: float = 20.0):
        """count records as (ax, ay, az, gx, gy, gz, timestamp_ns) tuples."""
        data = bytearray()
        want = count * RECORD_SIZE
        end = time.monotonic() + deadline_s
        while len(data) < want:
            left = end - time.monotonic()
            if left <= 0:
                raise TimeoutError(f"{len(data) // RECORD_SIZE} of {count} records")
            if select.select([self.fd], [], [], left)[0]:
                data += os.read(self.fd, want - len(data))
        return [
            SAMPLE.unpack_from(data, i * RECORD_SIZE) + TIMESTAMP.unpack_from(data, i * RECORD_SIZE + TIMESTAMP_OFFSET)
            for i in range(count)
        ]
