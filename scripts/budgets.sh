#!/bin/bash
# SPDX-License-Identifier: LGPL-2.1-or-later
#
# Resource budgets of accelcal on the boards it is built for (docs/benchmarks.md,
# "## budgets").  A benchmark, not a test: it measures, prints each figure with
# the command that gives it, and exits 1 only if a budget is exceeded (2 if a
# measurement could not be made).
#
#   scripts/budgets.sh [--native DIR] [--cross DIR]... [--seconds N] [--runs N]
#                      [--no-runtime] [--no-callgrind]
#
#   --native DIR   native build dir (default: $ACCELCAL_BUILD_DIR or build);
#                  its accelcald is the one that runs on the emulated MPU6050
#   --cross DIR    a cross build dir whose binaries are only sized (default:
#                  build-arm64 and build-armhf, where they exist)
#   --seconds N    length of the RSS and callgrind windows (default 20)
#   --runs N       start-ups timed (default 5)
#
# Figures:
#   size      stripped size of accelcald and calib-wizard, per architecture
#             (the target's own strip, --strip-all), and their NEEDED libraries
#   rss       accelcald at 1 kHz with 8 socket clients on the emulated device,
#             started as the package starts it (the readings socket passed
#             by systemd, LISTEN_FDS): VmHWM from /proc/PID/status (budget
#             < 8 MiB), with RssAnon, RssFile, Pss (smaps_rollup) and the
#             resident pages by what brings them in (smaps: the program, each
#             linked library with the libraries it pulls in, dlopen()ed
#             modules, heap, stack); then, not budgeted, the same with the
#             daemon binding the socket itself
#   startup   accelcald's start to READY=1 on NOTIFY_SOCKET (as systemd sees a
#             Type=notify service), on the emulated device
#   callgrind instructions per sample end to end, i.e. inside the sensor fd's
#             event callback (SourceRunner::onReadable: libiio refill and
#             decode, correction, JSON encoding, send to every client), counted
#             by valgrind --tool=callgrind over a window of --seconds at 1 kHz,
#             with 1 and with 8 clients; the difference / 7 is the cost of one
#             more client.  User-space instructions only (the kernel's side of
#             read() and send() is not counted).
#
# Needs root (the emulator makes a mount namespace), python3, dbus-daemon and,
# for the instruction counts, Debian's valgrind.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"

native=${ACCELCAL_BUILD_DIR:-build}
cross=()
seconds=20
runs=5
runtime=1
callgrind=1
rss_budget_kib=$((8 * 1024))

while [ $# -gt 0 ]; do
    case "$1" in
    --native) native=$2; shift 2 ;;
    --cross) cross+=("$2"); shift 2 ;;
    --seconds) seconds=$2; shift 2 ;;
    --runs) runs=$2; shift 2 ;;
    --no-runtime) runtime=0; shift ;;
    --no-callgrind) callgrind=0; shift ;;
    -h | --help) sed -n '3,/^set -euo/p' "$0" | sed -e '$d' -e 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "budgets: unknown argument $1" >&2; exit 2 ;;
    esac
done
if [ ${#cross[@]} -eq 0 ]; then
    for d in build-arm64 build-armhf; do [ -d "$d" ] && cross+=("$d"); done
fi

work=$(mktemp -d /tmp/accelcal-budgets.XXXXXX)
trap 'rm -rf "$work"' EXIT
status=0
over() { echo "  OVER BUDGET: $*"; status=1; }
broken() { echo "  FAILED: $*"; [ $status -ne 0 ] || status=2; }

# ---------------------------------------------------------------------------
# Stripped sizes.  The strip program follows the binary's ELF machine, so a
# cross build dir needs no configuration here.
strip_for() {
    case "$(readelf -h "$1" | sed -n 's/^ *Machine: *//p')" in
    AArch64) echo aarch64-linux-gnu-strip ;;
    ARM) echo arm-linux-gnueabihf-strip ;;
    *) echo strip ;;
    esac
}
arch_of() {
    case "$(readelf -h "$1" | sed -n 's/^ *Machine: *//p')" in
    AArch64) echo arm64 ;;
    ARM) echo armhf ;;
    *X86-64*) echo amd64 ;;
    *) echo unknown ;;
    esac
}

echo "== stripped size =="
for dir in "$native" "${cross[@]}"; do
    for bin in daemon/service/accelcald tools/calib_wizard/calib-wizard; do
        f=$dir/$bin
        if [ ! -x "$f" ]; then
            broken "$f is not built (ninja -C $dir $bin)"
            continue
        fi
        s=$(strip_for "$f")
        out=$work/$(basename "$f").$(arch_of "$f")
        "$s" --strip-all -o "$out" "$f"
        bytes=$(stat -c %s "$out")
        needed=$(readelf -d "$out" | sed -n 's/.*Shared library: \[\(.*\)\]/\1/p' | tr '\n' ' ')
        printf '  %-6s %-13s %8d bytes (%d KiB)  [%s --strip-all -o OUT %s; stat -c %%s OUT]\n' \
            "$(arch_of "$f")" "$(basename "$f")" "$bytes" $((bytes / 1024)) "$s" "$f"
        printf '         needs: %s\n' "$needed"
    done
done

[ $runtime -eq 1 ] || exit $status

# ---------------------------------------------------------------------------
# Run-time figures, on the emulated MPU6050 (tests/emulator/) with a private
# dbus-daemon.  The helper runs inside the emulator's mount namespace.
daemon=$native/daemon/service/accelcald
[ -x "$daemon" ] || { broken "$daemon is not built"; exit $status; }
[ "$(id -u)" = 0 ] || { broken "run-time figures need root (mount namespace)"; exit $status; }

cat >"$work/budget_run.py" <<'EOF'
# SPDX-License-Identifier: LGPL-2.1-or-later
"""Runs accelcald (optionally under valgrind) with a NOTIFY_SOCKET listener
and N readings-socket clients.  Prints one JSON object of figures."""
import json
import os
import selectors
import shlex
import shutil
import socket
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.environ["ACCELCAL_TEST_SUPPORT"])
from session_bus import start_session_bus  # noqa: E402


def wait_ready(notify, daemon, timeout):
    notify.settimeout(0.2)
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if daemon.poll() is not None:
            raise SystemExit(f"accelcald exited with {daemon.returncode} before READY=1")
        try:
            msg = notify.recv(4096).decode()
        except socket.timeout:
            continue
        if "READY=1" in msg.split("\n"):
            return time.monotonic()
    raise SystemExit("no READY=1 within %d s" % timeout)


def status_kib(pid, key, name="status"):
    with open(f"/proc/{pid}/{name}") as f:
        for line in f:
            if line.startswith(key + ":"):
                return int(line.split()[1])
    return None


def callgrind_totals(path, callee):
    """Total instructions, and the calls made to functions whose name
    contains `callee` (callgrind names a function once, then by its id)."""
    names, current, ir, calls = {}, None, None, 0
    with open(path) as f:
        for line in f:
            if line.startswith(("summary:", "totals:")):
                ir = int(line.split()[1])
            elif line.startswith("cfn="):
                ref = line[4:].strip()
                key, _, name = ref.partition(" ")
                if name:
                    names[key] = name
                current = names.get(key, key)
            elif line.startswith("calls=") and current and callee in current:
                calls += int(line[6:].split()[0])
            elif line.startswith("fn="):
                key, _, name = line[3:].strip().partition(" ")
                if name:
                    names[key] = name
    return ir, calls


def top_mappings(pid, count=6):
    """Resident KiB per mapped file (or [heap], [stack], anonymous), largest first."""
    rss, name = {}, None
    with open(f"/proc/{pid}/smaps") as f:
        for line in f:
            fields = line.split()
            if "-" in fields[0] and not fields[0].endswith(":"):
                name = os.path.basename(fields[5]) if len(fields) > 5 else "[anon]"
            elif fields[0] == "Rss:":
                rss[name] = rss.get(name, 0) + int(fields[1])
    top = sorted(rss.items(), key=lambda kv: -kv[1])[:count]
    return " ".join(f"{n}={k}" for n, k in top)


def dynamic(path):
    """SONAME and NEEDED entries of an ELF file (readelf -d)."""
    out = subprocess.run(["readelf", "-d", path], capture_output=True, text=True).stdout
    soname, needed = None, []
    for line in out.splitlines():
        if "(SONAME)" in line:
            soname = line.split("[", 1)[1].rstrip("]")
        elif "(NEEDED)" in line:
            needed.append(line.split("[", 1)[1].rstrip("]"))
    return soname, needed


def breakdown(pid, exe):
    """Resident KiB by who brings the pages in: the program, each library it
    links directly together with the libraries only that one pulls in
    (libiio -> libxml2 -> ICU, ...), the dynamic loader, libraries loaded
    later with dlopen() (NSS modules), and anonymous memory (heap, stack,
    other).  Each group: [resident, of which anonymous = private dirty]."""
    mappings, path = [], None
    with open(f"/proc/{pid}/smaps") as f:
        for line in f:
            fields = line.split()
            if "-" in fields[0] and not fields[0].endswith(":"):
                path = fields[5] if len(fields) > 5 else "[anon]"
                mappings.append([path, 0, 0])
            elif fields[0] == "Rss:":
                mappings[-1][1] += int(fields[1])
            elif fields[0] == "Anonymous:":
                mappings[-1][2] += int(fields[1])
    files = sorted({m[0] for m in mappings if m[0].startswith("/")})
    by_soname, needs = {}, {}
    for f in files:
        soname, needed = dynamic(f)
        by_soname[soname or os.path.basename(f)] = f
        needs[f] = needed
    exe = os.path.realpath(exe)
    exe_path = next((f for f in files if os.path.realpath(f) == exe), None)
    owner = {}
    if exe_path:
        owner[exe_path] = "accelcald"
        direct = [by_soname[n] for n in needs[exe_path] if n in by_soname]
        for d in direct:
            owner[d] = os.path.basename(d)
        # Breadth first from the direct libraries in link order: a library
        # needed by several goes to the first.
        queue = list(direct)
        while queue:
            lib = queue.pop(0)
            for n in needs.get(lib, []):
                dep = by_soname.get(n)
                if dep and dep not in owner:
                    owner[dep] = owner[lib]
                    queue.append(dep)
    groups = {}
    for path, rss, anon in mappings:
        if path.startswith("/"):
            base = os.path.basename(path)
            if base.startswith("ld-linux"):
                key = "ld.so"
            else:
                key = owner.get(path, "dlopen: " + base)
        elif path in ("[heap]", "[stack]"):
            key = path
        else:
            key = "[anon, vdso]"
        g = groups.setdefault(key, [0, 0, set()])
        g[0] += rss
        g[1] += anon
        if path.startswith("/") and key != os.path.basename(path):
            g[2].add(os.path.basename(path).split(".so")[0])
    return {k: [v[0], v[1], sorted(v[2])] for k, v in
            sorted(groups.items(), key=lambda kv: -kv[1][0]) if v[0]}


def start_daemon(command, env, listen_path):
    """accelcald as systemd starts it from accelcald.socket: the listening
    socket already bound and passed as fd 3 with LISTEN_FDS=1 and LISTEN_PID
    (set by a shell that then execs the daemon, so the PID is the daemon's).
    Without listen_path the daemon binds the socket itself (--socket)."""
    if listen_path is None:
        return subprocess.Popen(command, env=env), None
    listener = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    listener.bind(listen_path)
    listener.listen(64)
    daemon = subprocess.Popen(["/bin/sh", "-c", 'LISTEN_PID=$$ exec "$@"', "sh"] + command,
                              env=dict(env, LISTEN_FDS="1"), pass_fds=(3,),
                              preexec_fn=lambda: os.dup2(listener.fileno(), 3))
    return daemon, listener


class Clients:
    def __init__(self, path, count):
        self.sel = selectors.DefaultSelector()
        self.lines = [0] * count
        self.dropped = 0
        for i in range(count):
            s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
            s.connect(path)
            s.setblocking(False)
            self.sel.register(s, selectors.EVENT_READ, i)

    def pump(self, seconds):
        deadline = time.monotonic() + seconds
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                return
            for key, _ in self.sel.select(left):
                data = key.fileobj.recv(1 << 16)
                if not data:
                    raise SystemExit("accelcald closed a client")
                self.lines[key.data] += data.count(b"\n")
                self.dropped += data.count(b'"DROPPED"')

    def readings(self):
        return self.lines[0] - 1  # the HELLO line


def main():
    mode, daemon_path, rate, clients, seconds, runs, out = sys.argv[1:8]
    clients, seconds, runs = int(clients), float(seconds), int(runs)
    tmp = tempfile.mkdtemp(prefix="accelcal-budget.")
    bus, address = start_session_bus(tmp)
    path = os.path.join(tmp, "readings.sock")
    config = os.path.join(tmp, "accelcald.conf")
    open(config, "w").close()
    notify_path = os.path.join(tmp, "notify.sock")
    notify = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
    notify.bind(notify_path)
    env = dict(os.environ, NOTIFY_SOCKET=notify_path)
    command = [daemon_path, "--config", config, "--bus", address, "--socket", path,
               "--rate", rate, "--log-level", "warning",
               "--calibration", os.path.join(tmp, "calibration.conf")]
    result = {}
    try:
        if mode == "startup":
            times = []
            for _ in range(runs):
                start = time.monotonic()
                daemon = subprocess.Popen(command, env=env)
                times.append(wait_ready(notify, daemon, 60) - start)
                daemon.terminate()
                daemon.wait(timeout=20)
            times.sort()
            result = {"runs": runs, "min_ms": times[0] * 1e3,
                      "median_ms": times[len(times) // 2] * 1e3, "max_ms": times[-1] * 1e3}
        elif mode in ("rss", "rss-own-socket"):
            daemon, listener = start_daemon(command, env, path if mode == "rss" else None)
            wait_ready(notify, daemon, 60)
            c = Clients(path, clients)
            c.pump(seconds)
            pid = daemon.pid
            result = {"clients": clients, "seconds": seconds, "readings": c.readings(),
                      "dropped": c.dropped,
                      "VmHWM_kib": status_kib(pid, "VmHWM"), "VmRSS_kib": status_kib(pid, "VmRSS"),
                      "RssAnon_kib": status_kib(pid, "RssAnon"),
                      "RssFile_kib": status_kib(pid, "RssFile"),
                      "Pss_kib": status_kib(pid, "Pss", "smaps_rollup"),
                      "Threads": status_kib(pid, "Threads"),
                      "top_kib": top_mappings(pid),
                      "breakdown": breakdown(pid, daemon_path)}
            daemon.terminate()
            daemon.wait(timeout=20)
        elif mode == "callgrind":
            # Instrumentation starts off (start-up runs at near native speed)
            # and, once on, counts only inside the sensor fd's callback.
            cg_out = os.path.join(out, f"callgrind.{clients}.out")
            valgrind = ["valgrind", "--tool=callgrind", "--instr-atstart=no",
                        "--collect-atstart=no",
                        "--toggle-collect=accel::SourceRunner::onReadable*",
                        "--callgrind-out-file=" + cg_out]
            daemon = subprocess.Popen(valgrind + command, env=env,
                                      stderr=open(os.path.join(out, f"valgrind.{clients}.log"), "w"))
            wait_ready(notify, daemon, 300)
            c = Clients(path, clients)
            c.pump(3)  # warm up: every client past HELLO, the queues steady
            subprocess.run(["callgrind_control", "-i", "on", str(daemon.pid)], check=True,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            first = c.readings()
            c.pump(seconds)
            subprocess.run(["callgrind_control", "-i", "off", str(daemon.pid)], check=True,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            last = c.readings()
            daemon.terminate()
            daemon.wait(timeout=60)
            ir, publishes = callgrind_totals(cg_out, "StreamServer::publish")
            samples = last - first
            result = {"clients": clients, "samples": samples, "instructions": ir,
                      "per_sample": ir / samples if ir and samples else None,
                      "publishes": publishes,
                      "per_publish": ir / publishes if ir and publishes else None,
                      "dropped": c.dropped, "command": " ".join(map(shlex.quote, valgrind))}
    finally:
        bus.terminate()
        bus.wait(timeout=10)
        shutil.rmtree(tmp, ignore_errors=True)
    print(json.dumps(result))


if __name__ == "__main__":
    main()
EOF

emulate() {
    ACCELCAL_TEST_SUPPORT=$here/tests/support \
        tests/emulator/emulated-mpu6050 --rate 1000 -- python3 "$work/budget_run.py" "$@"
}
field() { python3 -c 'import json,sys; v=json.loads(sys.argv[1])[sys.argv[2]]; print(round(v) if isinstance(v,float) else v)' "$1" "$2"; }

print_breakdown() {
    python3 -c '
import json, sys
for group, (rss, anon, pulls) in json.loads(sys.argv[1])["breakdown"].items():
    extra = (" (with " + ", ".join(pulls) + ")") if pulls else ""
    print(f"    {rss:6d} KiB  {anon:5d} anon  {group}{extra}")' "$1"
}

# The budget run starts accelcald the way the package does: systemd binds
# the readings socket (accelcald.socket) and passes it; the daemon creates
# nothing itself.  The second run, informational, lets the daemon bind the
# socket (--socket): it then looks the group "accelcal" up for the socket's
# owner, and where that group is not in /etc/group (a build machine without
# the package) glibc goes on to the next NSS module of nsswitch.conf and
# dlopen()s libnss_systemd.  On a board the package's sysusers.d entry puts
# the group in /etc/group, so files answers and no module is loaded.
echo "== peak RSS: accelcald at 1 kHz, 8 clients, ${seconds} s, socket from systemd (budget) =="
if r=$(emulate rss "$daemon" 1000 8 "$seconds" 1 "$work" | tail -1); then
    hwm=$(field "$r" VmHWM_kib)
    echo "  VmHWM $hwm KiB (VmRSS $(field "$r" VmRSS_kib), RssAnon $(field "$r" RssAnon_kib)," \
        "RssFile $(field "$r" RssFile_kib), Pss $(field "$r" Pss_kib) KiB; $(field "$r" Threads)" \
        "thread(s)); $(field "$r" readings) readings per client, $(field "$r" dropped) DROPPED"
    echo "  resident at the end, by what brings it in (anon = private dirty: heap, relocated data):"
    print_breakdown "$r"
    echo "  [tests/emulator/emulated-mpu6050 --rate 1000 -- accelcald --rate 1000 ...," \
        "LISTEN_FDS=1 as from accelcald.socket; 8 clients; grep VmHWM /proc/PID/status;" \
        "/proc/PID/smaps]"
    if [ "$hwm" -lt "$rss_budget_kib" ]; then
        echo "  within budget: VmHWM $hwm KiB < $rss_budget_kib KiB"
    else
        over "VmHWM $hwm KiB >= $rss_budget_kib KiB"
    fi
else
    broken "RSS run"
fi
echo "== peak RSS, the same with the daemon binding the socket itself (not budgeted) =="
if r=$(emulate rss-own-socket "$daemon" 1000 8 "$seconds" 1 "$work" | tail -1); then
    echo "  VmHWM $(field "$r" VmHWM_kib) KiB (RssAnon $(field "$r" RssAnon_kib), RssFile" \
        "$(field "$r" RssFile_kib) KiB); $(field "$r" dropped) DROPPED;" \
        "libraries loaded with dlopen():" \
        "$(python3 -c 'import json,sys; print(" ".join(f"{k[8:]}={v[0]}" for k, v in json.loads(sys.argv[1])["breakdown"].items() if k.startswith("dlopen: ")) or "none")' "$r")"
    echo "  [accelcald --socket PATH --rate 1000 ...]"
else
    broken "RSS run with the daemon's own socket"
fi

echo "== start-up to READY=1 on the emulated device, $runs runs =="
if r=$(emulate startup "$daemon" 1000 0 0 "$runs" "$work" | tail -1); then
    echo "  min $(field "$r" min_ms) ms, median $(field "$r" median_ms) ms," \
        "max $(field "$r" max_ms) ms"
    echo "  [NOTIFY_SOCKET=SOCK accelcald --rate 1000 ...; time from exec to the READY=1 datagram]"
else
    broken "start-up run"
fi

[ $callgrind -eq 1 ] || exit $status
command -v valgrind >/dev/null || { broken "valgrind is not installed"; exit $status; }
echo "== instructions per sample (callgrind, 1 kHz, ${seconds} s window) =="
declare -A per pub batch
for n in 1 8; do
    if r=$(emulate callgrind "$daemon" 1000 "$n" "$seconds" 1 "$work" | tail -1); then
        per[$n]=$(field "$r" per_sample)
        echo "  $n client(s): $(field "$r" instructions) instructions / $(field "$r" samples)" \
            "samples = ${per[$n]} per sample; $(field "$r" publishes) publish() calls =" \
            "$(field "$r" per_publish) per publish ($(field "$r" dropped) DROPPED)"
        pub[$n]=$(field "$r" per_publish)
        batch[$n]=$(python3 -c "print(round($(field "$r" samples) / $(field "$r" publishes), 1))")
        [ "$n" != 1 ] || echo "  [$(field "$r" command) accelcald ...; callgrind_control -i on|off PID]"
    else
        broken "callgrind run with $n clients"
    fi
done
if [ -n "${per[1]:-}" ] && [ -n "${per[8]:-}" ]; then
    # Compare runs with similar samples per publish(): the per-publish work
    # (a refill, a wake-up) is spread over the batch, which grows when the
    # instrumented daemon falls behind the sensor.
    echo "  per extra client: $(((per[8] - per[1]) / 7)) instructions per sample" \
        "(samples per publish: ${batch[1]} with 1 client, ${batch[8]} with 8)"
fi
exit $status
