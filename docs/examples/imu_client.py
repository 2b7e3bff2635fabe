# SPDX-License-Identifier: LGPL-2.1-or-later
"""Prints COUNT readings (default 10) of the whole chip, the acceleration and
the angular rate of the same sample: seq t_ns x y z gx gy gz (m/s², rad/s;
the gyro's calibrated bias removed): imu_client.py [COUNT]."""
import itertools, sys, accelcal

try:
    with accelcal.Client(gyro=True) as client:
        if not client.info.has_gyro:  # an accelerometer-only device, or an older daemon
            sys.exit(f"imu_client.py: {client.address} has no gyroscope")
        for r in itertools.islice(client, int(sys.argv[1]) if len(sys.argv) > 1 else 10):
            print(r.seq, r.t_ns, r.x, r.y, r.z, *r.gyro)
except accelcal.ProtocolError as e:  # not accelcald, or a daemon too new
    sys.exit(f"imu_client.py: {e}")
