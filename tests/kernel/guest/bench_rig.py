# SPDX-License-Identifier: LGPL-2.1-or-later
"""Figures of the kernel rig, for docs/benchmarks.md (a meson benchmark, never
a test): guest boot, and what the real driver delivers from the emulated chip
at 200, 500 and 1000 Hz over five seconds of buffered capture.

usage (in the guest): python3 bench_rig.py
"""
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
import rig_test  # noqa: E402
from chip import PARAMS, write_attr  # noqa: E402
from iio_buffer import Buffer  # noqa: E402

SECONDS = 5


def uptime() -> float:
    return float(Path("/proc/uptime").read_text().split()[0])


def main() -> int:
    if not rig_test.in_guest():
        print("bench_rig: runs inside the kernel rig (tests/kernel/run-rig.sh)", file=sys.stderr)
        return 2
    print(f"python started at guest uptime {uptime():.2f} s")
    started = uptime()
    chip = rig_test.chip()
    device = rig_test.device()
    print(f"driver and chip loaded, device bound: {uptime() - started:.2f} s")
    write_attr(PARAMS / "gyro_counter", 1)
    for hz in (200, 500, 1000):
        write_attr(device / "sampling_frequency", hz)
        with Buffer(device):
            pass  # applies the rate (see test_driver.set_rate)
        before = {name: chip.counter(name) for name in ("samples", "interrupts", "overflows")}
        t0 = time.monotonic()
        with Buffer(device, length=4 * hz) as buffer:
            records = buffer.read(SECONDS * hz, deadline_s=10 * SECONDS)
        elapsed = time.monotonic() - t0
        delta = {name: chip.counter(name) - before[name] for name in before}
        numbers = [r[3] & 0xFFFF for r in records]
        lost = sum(((b - a) & 0xFFFF) - 1 for a, b in zip(numbers, numbers[1:]))
        print(f"{hz:5d} Hz: {len(records)} records in {elapsed:.2f} s ({len(records) / elapsed:.0f}/s), "
              f"lost {lost}, FIFO overflows {delta['overflows']}, "
              f"{delta['interrupts'] / max(delta['samples'], 1):.2f} interrupts per sample")
    write_attr(PARAMS / "gyro_counter", 0)
    chip.unload()
    return 0


if __name__ == "__main__":
    sys.exit(main())
