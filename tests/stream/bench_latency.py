# SPDX-License-Identifier: LGPL-2.1-or-later
"""End-to-end latency benchmark of the real accelcald (issue 17), run under
tests/emulator/emulated-mpu6050 --rate R: sample time (t_ns, the driver's
CLOCK_REALTIME stamp) to the moment a client holds its line, and the
daemon's CPU from /proc/PID/schedstat, for
  (a) 64 clients at the default latency, (b) one 2 ms client among 64,
  (c) 64 clients at 2 ms, (d) one default client, (e) one 2 ms client;
then, in the same run, the idle daemon (wake-ups over --idle-seconds, with
the watchdog systemd's WatchdogSec=20s would give, and the time from a
client's connect to its first reading), and a bare libiio reader,
iio_readdev, on the same channels with the buffer sizes accelcald uses by
default and for 2 ms, while accelcald idles.

    emulated-mpu6050 --rate R -- python3 bench_latency.py ACCELCALD STREAM_BENCH R SECONDS
        [--idle-seconds 30] [--cases abcde]
"""
import argparse
import json
import os
import re
import socket
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "support"))
sys.path.insert(0, os.path.join(HERE, "..", "emulator"))
from emu_client import EmuClient  # noqa: E402
from sd_notify import NotifySocket  # noqa: E402
from session_bus import start_session_bus  # noqa: E402

WATCHDOG_USEC = 20_000_000  # accelcald.service: WatchdogSec=20s
IDLE_TIMEOUT_S = 2


def switches(pid):
    total = 0
    for tid in os.listdir(f"/proc/{pid}/task"):
        with open(f"/proc/{pid}/task/{tid}/status") as f:
            for line in f:
                if line.startswith(("voluntary_ctxt_switches", "nonvoluntary_ctxt_switches")):
                    total += int(line.split()[1])
    return total


def cpu_ns(pid):
    with open(f"/proc/{pid}/schedstat") as f:
        return int(f.read().split()[0])


def samples_per_refill(rate, ms):
    return max(1, int(ms * rate / 1000 + 1e-9))


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("accelcald")
    parser.add_argument("bench")
    parser.add_argument("rate", type=float)
    parser.add_argument("seconds", type=float)
    parser.add_argument("--idle-seconds", type=float, default=30)
    parser.add_argument("--cases", default="abcde")
    parser.add_argument("--no-idle", action="store_true", help="leave out the idle daemon")
    parser.add_argument("--no-reader", action="store_true", help="leave out iio_readdev")
    parser.add_argument("--bench-args", default="",
                        help="more stream-bench options for every case (e.g. --temp)")
    args = parser.parse_args()
    rate = args.rate
    results = []

    def bench(*extra):
        out = subprocess.run([args.bench, "--rate", str(rate), "--seconds", str(args.seconds),
                              *extra], capture_output=True, text=True)
        line = out.stdout.strip() or out.stderr.strip()
        print(line, flush=True)
        results.append(line)
        return out.returncode

    status = 0
    with tempfile.TemporaryDirectory(prefix="accelcal-latency.") as tmp:
        bus, address = start_session_bus(tmp)
        path = os.path.join(tmp, "readings.sock")
        config = os.path.join(tmp, "accelcald.conf")
        open(config, "w").close()
        notify = NotifySocket(tmp)
        env = dict(os.environ, NOTIFY_SOCKET=notify.path, WATCHDOG_USEC=str(WATCHDOG_USEC))
        env.pop("WATCHDOG_PID", None)
        daemon = subprocess.Popen(
            [args.accelcald, "--config", config, "--bus", address, "--socket", path,
             "--rate", str(rate), "--log-level", "warning", "--idle-timeout", str(IDLE_TIMEOUT_S),
             "--calibration", os.path.join(tmp, "calibration.conf")], env=env)
        try:
            deadline = time.monotonic() + 60
            while not any(m.get("READY") == "1" for m in notify.poll()):
                if daemon.poll() is not None or time.monotonic() > deadline:
                    return 1
                time.sleep(0.05)
            connect = ["--connect", path, "--pid", str(daemon.pid)]
            cases = {
                "a": ("(a) 64 clients, default latency", ["--clients", "64"]),
                "b": ("(b) one 2 ms client among 64", ["--clients", "64", "--fast", "1"]),
                "c": ("(c) 64 clients at 2 ms", ["--clients", "64", "--fast", "64"]),
                "d": ("(d) one client, default latency", ["--clients", "1"]),
                "e": ("(e) one client at 2 ms", ["--clients", "1", "--fast", "1"]),
            }
            for key in args.cases:
                name, extra = cases[key]
                print(f"== {rate:g} Hz {name}", flush=True)
                # 2.5 s apart: the refill the previous case left has grown back.
                time.sleep(2.5)
                status |= bench(*connect, "--warmup", "2", *extra, *args.bench_args.split())

            with EmuClient() as emu:
                if not args.no_idle:
                    print(f"== {rate:g} Hz idle (idle-timeout {IDLE_TIMEOUT_S} s, "
                          f"WATCHDOG_USEC={WATCHDOG_USEC})", flush=True)
                    deadline = time.monotonic() + 30
                    while emu.status()["buffer_enabled"]:
                        if time.monotonic() > deadline:
                            print("accelcald did not go idle")
                            return 1
                        time.sleep(0.1)
                    time.sleep(0.5)
                    pings = sum(1 for m in notify.poll() if m.get("WATCHDOG") == "1")
                    s0, c0 = switches(daemon.pid), cpu_ns(daemon.pid)
                    time.sleep(args.idle_seconds)
                    s1, c1 = switches(daemon.pid), cpu_ns(daemon.pid)
                    pings = sum(1 for m in notify.poll() if m.get("WATCHDOG") == "1") - pings
                    line = (f"idle {args.idle_seconds:g} s: {s1 - s0} wake-ups "
                            f"({(s1 - s0) / args.idle_seconds:.3f}/s), of which {pings} WATCHDOG=1 "
                            f"pings; CPU {(c1 - c0) / 1e3:.0f} us")
                    print(line, flush=True)
                    results.append(line)

                    # Connect to the idle daemon: time to the first reading.
                    started = time.monotonic()
                    sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
                    sock.settimeout(10)
                    sock.connect(path)
                    stream = sock.makefile("rb")
                    first = None
                    while first is None:
                        message = json.loads(stream.readline())
                        if message["class"] == "ACCEL":
                            first = message
                    waited = time.monotonic() - started
                    sock.close()
                    line = (f"wake-up: first reading {waited * 1e3:.0f} ms after connecting to the "
                            f"idle daemon (its sample {(time.time_ns() - first['t_ns']) / 1e6:.0f} ms "
                            "old when read)")
                    print(line, flush=True)
                    results.append(line)

                if not args.no_reader:
                    # The bare reader, while accelcald idles again (the buffer is free).
                    deadline = time.monotonic() + 30
                    while emu.status()["buffer_enabled"]:
                        if time.monotonic() > deadline:
                            return 1
                        time.sleep(0.1)
                    # iio_readdev writes with stdio: into a pipe, 4 KiB at a time
                    # (its CPU as a user runs it, but the latency of stdio's
                    # buffer); with stdbuf -o0 every sample's channels are
                    # written at once (its latency, at a write per channel).
                    runs = [("default", n40, []) for n40 in [max(1, round(rate * 40 / 1000))]]
                    runs += [("2 ms", samples_per_refill(rate, 2), [])]
                    runs += [(label + ", stdbuf -o0", n, ["stdbuf", "-o0"]) for label, n, _ in runs]
                    for label, n, wrapper in runs:
                        print(f"== {rate:g} Hz {' '.join(wrapper)} iio_readdev -b {n} "
                              f"({label} refill of accelcald)", flush=True)
                        reader = subprocess.Popen(
                            wrapper + ["iio_readdev", "-u", "local:", "-b", str(n), "mpu6050",
                                       "accel_x", "accel_y", "accel_z", "timestamp"],
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
                        out = subprocess.run(
                            [args.bench, "--records", "16:8", "--pid", str(reader.pid), "--seconds",
                             str(args.seconds), "--warmup", "2"], stdin=reader.stdout,
                            capture_output=True, text=True)
                        reader.terminate()
                        reader.wait(timeout=10)
                        line = out.stdout.strip() or out.stderr.strip()
                        print(line, flush=True)
                        results.append(line)
                        status |= out.returncode
        finally:
            daemon.terminate()
            daemon.wait(timeout=20)
            notify.close()
            bus.terminate()
            bus.wait(timeout=10)
    return status


if __name__ == "__main__":
    sys.exit(main())
