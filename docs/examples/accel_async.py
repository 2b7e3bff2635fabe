# SPDX-License-Identifier: LGPL-2.1-or-later
"""asyncio: raw and corrected readings, binary records, for 10 s or COUNT readings."""
import asyncio, sys, accelcal


async def main(count):
    async with accelcal.AsyncClient(raw=True, binary=True) as client:
        print("#", client.info.device, "calibrated" if client.info.calibrated else "uncalibrated")
        async for r in client:
            print(r.seq, r.t_ns, r.x, r.y, r.z, *r.raw)
            count -= 1
            if count == 0:
                break

try:
    asyncio.run(asyncio.wait_for(main(int(sys.argv[1]) if len(sys.argv) > 1 else 10), 10))
except accelcal.ProtocolError as e:  # not accelcald, or a daemon too new
    sys.exit(f"accel_async.py: {e}")
except TimeoutError:
    sys.exit("accel_async.py: no readings within 10 s")
