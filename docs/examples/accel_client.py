# SPDX-License-Identifier: LGPL-2.1-or-later
"""Prints COUNT readings (default 10) at RATE_HZ: accel_client.py [COUNT [RATE_HZ]]."""
import itertools, sys, accelcal

try:
    with accelcal.Client(rate_hz=float(sys.argv[2]) if len(sys.argv) > 2 else None) as client:
        for r in itertools.islice(client, int(sys.argv[1]) if len(sys.argv) > 1 else 10):
            print(r.seq, r.t_ns, r.x, r.y, r.z)
except accelcal.ProtocolError as e:  # not accelcald, or a daemon too new
    sys.exit(f"accel_client.py: {e}")
