# SPDX-License-Identifier: LGPL-2.1-or-later
"""The wake-up path through the real driver (issue 17), for docs/benchmarks.md
(a meson benchmark, never a test): accelcald at 1 kHz on the real
inv_mpu6050 driver and the emulated chip, one client asking for 2 ms and one
at the default latency (stream-bench --connect, as on the emulator), and
the daemon's CPU.  Latency is from the driver's timestamp of a sample
(CLOCK_REALTIME, the driver's default clock) to the moment the client holds
its line, all on the guest's clocks: a figure of QEMU's software emulation
(TCG), not of a board.

usage (in the guest): python3 bench_latency_rig.py [SECONDS]
"""
import os
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
import rig_test  # noqa: E402
from daemon import BUILD_DIR, Daemon, PrivateBus, Readings  # noqa: E402

STREAM_BENCH = Path(os.environ.get("ACCELCAL_STREAM_BENCH",
                                   BUILD_DIR / "tests" / "stream" / "stream-bench"))
RATE = 1000


def uptime() -> float:
    return float(Path("/proc/uptime").read_text().split()[0])


def interrupts(name: str) -> int:
    """The chip's interrupts so far, from /proc/interrupts (all CPUs)."""
    for line in Path("/proc/interrupts").read_text().splitlines():
        if name in line:
            return sum(int(f) for f in line.split()[1:] if f.isdigit())
    return 0


def main() -> int:
    if not rig_test.in_guest():
        print("bench_latency_rig: runs inside the kernel rig (tests/kernel/run-rig.sh)",
              file=sys.stderr)
        return 2
    seconds = float(sys.argv[1]) if len(sys.argv) > 1 else 10
    chip = rig_test.chip()
    rig_test.device()
    bus = PrivateBus()
    daemon = Daemon(bus, "--rate", str(RATE), "--log-level", "warning")
    status = 1
    try:
        daemon.wait_state("streaming")
        probe = Readings(daemon.socket)
        hello = probe.hello
        probe.close()
        print(f"accelcald streaming at {hello['rate_hz']} Hz (temperature in the buffer: "
              f"{hello.get('temperature')}), guest uptime {uptime():.1f} s", flush=True)
        before = {name: chip.counter(name) for name in ("samples", "interrupts", "overflows")}
        irq0 = interrupts("inv_mpu")
        t0 = time.monotonic()
        out = subprocess.run(
            [str(STREAM_BENCH), "--connect", str(daemon.socket), "--pid", str(daemon.process.pid),
             "--rate", str(RATE), "--clients", "2", "--fast", "1", "--seconds", str(seconds),
             "--warmup", "2"], capture_output=True, text=True)
        elapsed = time.monotonic() - t0
        delta = {name: chip.counter(name) - before[name] for name in before}
        print(out.stdout.strip() or out.stderr.strip(), flush=True)
        print(f"chip over {elapsed:.1f} s: {delta['samples']} samples, {delta['interrupts']} "
              f"interrupts ({delta['interrupts'] / max(delta['samples'], 1):.2f} per sample, "
              f"/proc/interrupts {interrupts('inv_mpu') - irq0}), FIFO overflows "
              f"{delta['overflows']}; guest load average {Path('/proc/loadavg').read_text().strip()}",
              flush=True)
        status = out.returncode
    finally:
        daemon.stop()
        bus.close()
        chip.unload()
    return status


if __name__ == "__main__":
    sys.exit(main())
