# SPDX-License-Identifier: LGPL-2.1-or-later
"""emulated-mpu6050 --no-gyro: a part with the accelerometer alone (no
anglvel channels), which the daemon must serve as it always has."""

import os
import struct
import subprocess

from emu_client import EmuClient

DEV = "/sys/bus/iio/devices/iio:device0"


def test_no_anglvel_channels_and_the_accelerometer_streams():
    info = subprocess.run(["iio_info", "-u", "local:"], capture_output=True, text=True,
                          check=True).stdout
    assert "iio:device0: mpu6050 (buffer capable)" in info
    assert "anglvel" not in info
    assert not any(name.startswith("in_anglvel") for name in os.listdir(DEV))
    assert not any("anglvel" in name for name in os.listdir(DEV + "/scan_elements"))
    assert EmuClient.truth()["gyro"] is None
    data = subprocess.run(["iio_readdev", "-u", "local:", "-t", "trigger0", "-b", "8", "-s", "40",
                           "mpu6050", "accel_x", "accel_y", "accel_z", "timestamp"],
                          capture_output=True, check=True, timeout=60).stdout
    assert len(data) == 40 * 16
    with EmuClient() as emu:
        z = emu.status()["true_counts"][2]
        assert emu.status()["gyro"] is False
    mean_z = sum(struct.unpack_from(">h", data, i + 4)[0] for i in range(0, len(data), 16)) / 40
    assert abs(mean_z - z) < 30
