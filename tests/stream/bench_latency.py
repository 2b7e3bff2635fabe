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
        [--idle-seconds 30] [--cases abcde] [--no-idle] [--no-reader]
        [--reader all|unbuffered] [--no-temp-scan] [--bench-args=--temp]
        [--watchdog-usec USEC] [--trace CASES [--trace-seconds 4]]

--no-temp-scan: a device without the temperature scan element (accel only);
--bench-args=--temp (--gyro): every client watches with "temp":true ("gyro":true); --trace: where
the 2 ms client's latency goes, from tracefs (see trace_stages()).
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
DEVICE = "/sys/bus/iio/devices/iio:device0"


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


TRACING = "/sys/kernel/tracing"
TRACE_EVENTS = ("syscalls/sys_enter_write", "syscalls/sys_enter_read", "syscalls/sys_exit_read",
                "syscalls/sys_enter_sendto", "syscalls/sys_enter_recvfrom",
                "syscalls/sys_exit_recvfrom", "sched/sched_wakeup", "sched/sched_switch")
TRACE_LINE = re.compile(r"^\s*.+?-(\d+)\s+\[\d+\]\s+\S+\s+([\d.]+): (\w+)(.*)$")


def tracefs(name, value):
    with open(os.path.join(TRACING, name), "w") as f:
        f.write(value)


def trace_stages(bench_pid, daemon_pid, seconds, period):
    """Where the 2 ms client's latency goes: tracefs events of the simulator
    (the kernel's stand-in), accelcald and the fast client's
    thread, one refill followed from the simulator's write() into the device
    FIFO to accelcald's read() of it, its send() to the client and the
    client's recv()."""
    if not os.path.isdir(os.path.join(TRACING, "events")):
        subprocess.run(["mount", "-t", "tracefs", "nodev", TRACING], check=False)
    time.sleep(2 + 2)  # the warm-up, and into the measured window
    tasks = sorted(int(t) for t in os.listdir(f"/proc/{bench_pid}/task"))
    fast_tid = tasks[-1]  # the fast clients' thread, started after the main one
    # emulated-mpu6050 forks the simulator, then runs us: our sibling.
    parent = os.getppid()
    with open(f"/proc/{parent}/task/{parent}/children") as f:
        siblings = [int(p) for p in f.read().split() if int(p) != os.getpid()]
    emulator = siblings[0] if siblings else parent
    tracefs("tracing_on", "0")
    tracefs("trace", "")
    tracefs("trace_clock", "mono")
    tracefs("buffer_size_kb", "32768")
    for event in TRACE_EVENTS:
        tracefs(f"events/{event}/enable", "1")
    tracefs("tracing_on", "1")
    time.sleep(seconds)
    tracefs("tracing_on", "0")
    with open(os.path.join(TRACING, "trace")) as f:
        text = f.read()
    for event in TRACE_EVENTS:
        tracefs(f"events/{event}/enable", "0")
    tracefs("trace", "")
    tracefs("buffer_size_kb", "1408")
    return analyse_trace(text, emulator, daemon_pid, fast_tid, period)


def analyse_trace(text, emulator, daemon, fast, period):
    events = []
    for line in text.splitlines():
        m = TRACE_LINE.match(line)
        if m:
            events.append((float(m.group(2)), int(m.group(1)), m.group(3), m.group(4)))

    def fd_of(rest):
        m = re.match(r"\(fd: (\w+),", rest)
        return int(m.group(1), 16) if m and m.group(1).startswith("0x") else int(m.group(1)) if m else None

    def busiest(pid, name):
        counts = {}
        for _, p, n, rest in events:
            if p == pid and n == name and fd_of(rest) is not None:
                counts[fd_of(rest)] = counts.get(fd_of(rest), 0) + 1
        return max(counts, key=counts.get) if counts else None

    # The FIFO's fd in the simulator, the device's in accelcald, the fast
    # client's socket on both sides: each the busiest of its kind.
    emu_fd, dev_fd = busiest(emulator, "sys_write"), busiest(daemon, "sys_read")
    send_fd, recv_fd = busiest(daemon, "sys_sendto"), busiest(fast, "sys_recvfrom")
    def completions(pid, name, fd):
        """When `pid`'s calls `name` on `fd` returned without an error: the
        entry ("(fd: N, ...") says which fd, the return that follows counts."""
        times, on_fd = [], False
        for t, p, n, rest in events:
            if p != pid or n != name:
                continue
            if rest.startswith("("):
                on_fd = fd_of(rest) == fd
            else:
                if on_fd and not rest.strip().startswith("-> 0xfff"):
                    times.append(t)
                on_fd = False
        return times

    reads = completions(daemon, "sys_read", dev_fd)
    recvs = completions(fast, "sys_recvfrom", recv_fd)
    writes, sends = [], []
    waits = {emulator: [], daemon: [], fast: []}
    woken = {}
    for t, pid, name, rest in events:
        if name == "sched_wakeup":
            woken_pid = int(re.search(r"pid=(\d+)", rest).group(1))
            if woken_pid in waits:
                woken[woken_pid] = t
        elif name == "sched_switch":
            next_pid = int(re.search(r"next_pid=(\d+)", rest).group(1))
            if next_pid in woken:
                waits[next_pid].append(t - woken.pop(next_pid))
        elif pid == emulator and name == "sys_write" and fd_of(rest) == emu_fd:
            writes.append(t)
        elif pid == daemon and name == "sys_sendto" and fd_of(rest) == send_fd:
            sends.append(t)

    def percentiles(values):
        values = sorted(values)
        if not values:
            return "none"
        at = lambda p: values[int(p * (len(values) - 1))] * 1e6
        return f"p50 {at(0.5):.0f} us p90 {at(0.9):.0f} us p99 {at(0.99):.0f} us max {at(1):.0f} us"

    stages = {"simulator write -> accelcald read": [], "accelcald read -> send": [],
              "send -> client recv": []}
    i = j = k = 0
    for w in writes:
        while i < len(reads) and reads[i] < w:
            i += 1
        while j < len(sends) and i < len(reads) and sends[j] < reads[i]:
            j += 1
        while k < len(recvs) and j < len(sends) and recvs[k] < sends[j]:
            k += 1
        if k >= len(recvs):
            break
        stages["simulator write -> accelcald read"].append(reads[i] - w)
        stages["accelcald read -> send"].append(sends[j] - reads[i])
        stages["send -> client recv"].append(recvs[k] - sends[j])
    # The simulator writes a group when its last sample is due, on a grid
    # of exactly one refill's period: its lateness against that grid (the
    # lowest percentile's phase).
    lines = [f"trace ({len(writes)} refills): the simulator's FIFO fd {emu_fd}, accelcald's device "
             f"fd {dev_fd} and send fd {send_fd}, the client's fd {recv_fd} (thread {fast})"]
    if period > 0 and writes:
        phases = sorted(w % period for w in writes)
        base = phases[len(phases) // 100]
        late = [((w - base) % period) for w in writes]
        late = [x if x < 0.9 * period else 0 for x in late]
        lines.append(f"  simulator late against its {period * 1e3:.1f} ms grid: {percentiles(late)}")
    for name, values in stages.items():
        lines.append(f"  {name}: {percentiles(values)}")
    for pid, label in ((emulator, "simulator"), (daemon, "accelcald"), (fast, "client thread")):
        lines.append(f"  {label} woken to running: {percentiles(waits[pid])}")
    return lines


def ns_per_sample(line):
    match = re.search(r"\((\d+) ns per sample\)", line) or re.search(r", (\d+) ns per sample", line)
    return int(match.group(1)) if match else None


def ratio_lines(per_sample, rate):
    """accelcald's CPU per sample over the bare reader's with its buffer
    size, round by round (each pair measured minutes apart at most), and
    the median of the rounds' ratios."""
    lines = []
    for key, ms, label in (("d", 40, "default refill"), ("e", 2, "2 ms refill")):
        n = samples_per_refill(rate, ms) if ms == 2 else max(1, round(rate * 40 / 1000))
        ours, bare = per_sample.get(key, []), per_sample.get(f"reader {n}", [])
        ratios = sorted(a / b for a, b in zip(ours, bare) if a and b)
        if not ratios:
            continue
        median = ratios[len(ratios) // 2] if len(ratios) % 2 else \
            (ratios[len(ratios) // 2 - 1] + ratios[len(ratios) // 2]) / 2
        lines.append(f"ratio {label} ({key}) / iio_readdev -b {n}: "
                     f"{', '.join(f'{r:.2f}' for r in ratios)}; median {median:.2f} over "
                     f"{len(ratios)} rounds (accelcald {sorted(ours)} ns, reader {sorted(bare)} ns)")
    return lines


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
    parser.add_argument("--watchdog-usec", type=int, default=WATCHDOG_USEC,
                        help="WATCHDOG_USEC for accelcald (0: no watchdog, as WatchdogSec=0)")
    parser.add_argument("--no-temp-scan", action="store_true",
                        help="the device puts no temperature in the buffer (accel only)")
    parser.add_argument("--reader", choices=["all", "unbuffered"], default="all",
                        help="iio_readdev through stdio as well as with stdbuf -o0, or only the latter")
    parser.add_argument("--trace", default="", metavar="CASES",
                        help="trace these cases (tracefs: system calls and scheduler events) and "
                             "say where the 2 ms client's latency goes, stage by stage")
    parser.add_argument("--trace-seconds", type=float, default=4)
    parser.add_argument("--rounds", type=int, default=1,
                        help="repeat the cases and the readers, interleaved, and report the "
                             "median ratio of accelcald's CPU per sample to the reader's")
    parser.add_argument("--bench-args", default="",
                        help="more stream-bench options for every case (e.g. --temp)")
    args = parser.parse_args()
    rate = args.rate
    results = []

    def bench(*extra, trace=False):
        proc = subprocess.Popen([args.bench, "--rate", str(rate), "--seconds", str(args.seconds),
                                 *extra], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                text=True)
        stages = None
        if trace:
            refill_ms = 2 if "--fast" in extra else 40
            stages = trace_stages(proc.pid, daemon.pid, args.trace_seconds,
                                  samples_per_refill(rate, refill_ms) / rate)
        stdout, stderr = proc.communicate()
        if stages:
            for stage in stages:
                print(stage, flush=True)
                results.append(stage)
        line = stdout.strip() or stderr.strip()
        print(line, flush=True)
        results.append(line)
        return proc.returncode, line

    if args.no_temp_scan:
        # As a driver without the temperature scan element: libiio then
        # sees in_temp as a plain attribute channel, and accelcald streams
        # accel + timestamp only.
        for sub in ("scan_elements", "buffer0"):
            for suffix in ("en", "index", "type"):
                try:
                    os.unlink(os.path.join(DEVICE, sub, f"in_temp_{suffix}"))
                except FileNotFoundError:
                    pass
    temp_scan = os.path.exists(os.path.join(DEVICE, "scan_elements", "in_temp_en"))

    status = 0
    per_sample = {}  # CPU ns per sample, each round: cases by key, "reader N" by -b N
    with tempfile.TemporaryDirectory(prefix="accelcal-latency.") as tmp:
        bus, address = start_session_bus(tmp)
        path = os.path.join(tmp, "readings.sock")
        config = os.path.join(tmp, "accelcald.conf")
        open(config, "w").close()
        notify = NotifySocket(tmp)
        env = dict(os.environ, NOTIFY_SOCKET=notify.path)
        env.pop("WATCHDOG_PID", None)
        env.pop("WATCHDOG_USEC", None)
        if args.watchdog_usec > 0:
            env["WATCHDOG_USEC"] = str(args.watchdog_usec)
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
            with socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) as sock:
                sock.settimeout(10)
                sock.connect(path)
                hello = json.loads(sock.makefile("rb").readline())
            line = (f"scan: accel{' + temp' if temp_scan else ''} + timestamp; HELLO says "
                    f"temperature {str(hello.get('temperature')).lower()}")
            print(line, flush=True)
            results.append(line)
            cases = {
                "a": ("(a) 64 clients, default latency", ["--clients", "64"]),
                "b": ("(b) one 2 ms client among 64", ["--clients", "64", "--fast", "1"]),
                "c": ("(c) 64 clients at 2 ms", ["--clients", "64", "--fast", "64"]),
                "d": ("(d) one client, default latency", ["--clients", "1"]),
                "e": ("(e) one client at 2 ms", ["--clients", "1", "--fast", "1"]),
            }
            for round_ in range(args.rounds):
                if args.rounds > 1:
                    print(f"== round {round_ + 1} of {args.rounds}", flush=True)
                for key in args.cases:
                    name, extra = cases[key]
                    print(f"== {rate:g} Hz {name}", flush=True)
                    # 2.5 s apart: the refill the previous case left has grown back.
                    time.sleep(2.5)
                    code, line = bench(*connect, "--warmup", "2", *extra,
                                       *args.bench_args.split(), trace=key in args.trace)
                    status |= code
                    per_sample.setdefault(key, []).append(ns_per_sample(line))

                with EmuClient() as emu:
                    if not args.no_idle and round_ == 0:
                        print(f"== {rate:g} Hz idle (idle-timeout {IDLE_TIMEOUT_S} s, "
                              f"WATCHDOG_USEC={args.watchdog_usec})", flush=True)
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
                        if args.reader == "unbuffered":
                            runs = [r for r in runs if r[2]]
                        # The channels accelcald reads (16-byte records either
                        # way: the timestamp is aligned to 8).
                        channels = ["accel_x", "accel_y", "accel_z"] + (["temp"] if temp_scan else [])
                        for label, n, wrapper in runs:
                            print(f"== {rate:g} Hz {' '.join(wrapper)} iio_readdev -b {n} "
                                  f"({label} refill of accelcald)", flush=True)
                            reader = subprocess.Popen(
                                wrapper + ["iio_readdev", "-u", "local:", "-b", str(n), "mpu6050",
                                           *channels, "timestamp"],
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
                            if wrapper:
                                per_sample.setdefault(f"reader {n}", []).append(ns_per_sample(line))
        finally:
            daemon.terminate()
            daemon.wait(timeout=20)
            notify.close()
            bus.terminate()
            bus.wait(timeout=10)
    for line in ratio_lines(per_sample, rate):
        print(line, flush=True)
    return status


if __name__ == "__main__":
    sys.exit(main())
