# SPDX-License-Identifier: LGPL-2.1-or-later
"""emulated-mpu6050 --no-buffer: raw attributes only, as without an IRQ."""

import os
import subprocess

from emu_client import EmuClient


def test_no_buffer_device_has_raw_attributes_only():
    info = subprocess.run(["iio_info", "-u", "local:"], capture_output=True, text=True,
                          check=True).stdout
    assert "iio:device0: mpu6050" in info
    assert "buffer capable" not in info
    assert not os.path.exists("/dev/iio:device0")
    with EmuClient() as emu:
        emu.orient(0, -1, 0)
        target = emu.status()["true_counts"]
    values = [int(subprocess.run(["iio_attr", "-u", "local:", "-c", "mpu6050", "accel_y", "raw"],
                                 capture_output=True, text=True, check=True).stdout)
              for _ in range(10)]
    assert abs(sum(values) / len(values) - target[1]) < 40
