#!/bin/bash
# SPDX-License-Identifier: LGPL-2.1-or-later
#
# The main job, on an emulated MPU6050 (scripts/quickstart.sh demo runs it):
#   a private D-Bus daemon, accelcald with a temporary calibration file and
#   socket, calib-wizard guiding a nine-pose calibration while a simulated
#   person turns the board as the screen asks, the summary, then corrected
#   readings streaming from the socket.
#
# usage: scripts/demo.sh [BUILD_DIR]      (default: ./build)
#
# Nothing outside a temporary directory is touched: the emulator gives us a
# private mount namespace, the bus is our own, and so are the files.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=$(cd "${1:-$here/build}" && pwd)

if [ -z "${ACCELCAL_EMU_CONTROL:-}" ]; then
    [ "$(id -u)" = 0 ] || { echo "demo: run as root (the emulator makes a mount namespace)" >&2; exit 1; }
    # Local g of Chongqing, where the paper was measured: not 9.80665.
    exec "$here/tests/emulator/emulated-mpu6050" --seed "${ACCELCAL_DEMO_SEED:-7}" \
        --gravity "${ACCELCAL_DEMO_GRAVITY:-9.7915}" -- "$0" "$build"
fi

wizard="$build/tools/calib_wizard/calib-wizard"
daemon="$build/daemon/service/accelcald"
for program in "$wizard" "$daemon"; do
    [ -x "$program" ] || { echo "demo: $program is missing: build first (meson compile -C $build)" >&2; exit 1; }
done

work=$(mktemp -d /tmp/accelcal-demo.XXXXXX)
pids=()
cleanup() {
    local pid
    for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
    for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null || true; done
    rm -rf "$work"
}
trap cleanup EXIT

step() { printf '\n==> %s\n' "$*"; }

step "A private D-Bus daemon"
bus="unix:path=$work/bus"
dbus-daemon --config-file="$here/tests/cli/private-bus.conf" --address="$bus" --nofork \
    --nopidfile 2>"$work/dbus.log" &
pids+=($!)
for _ in $(seq 100); do [ -S "$work/bus" ] && break; sleep 0.1; done
echo "bus: $bus"

step "accelcald on the emulated MPU6050 (true S and O: $ACCELCAL_EMU_TRUTH)"
gravity=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["gravity"])' "$ACCELCAL_EMU_TRUTH")
: >"$work/accelcald.conf"
"$daemon" --config "$work/accelcald.conf" --bus "$bus" --socket "$work/readings.sock" \
    --calibration "$work/calibration.conf" --rate 50 --gravity "$gravity" \
    --log-level notice 2>"$work/accelcald.log" &
pids+=($!)
for _ in $(seq 100); do
    if "$wizard" --bus "$bus" status >/dev/null 2>&1 && [ -S "$work/readings.sock" ]; then break; fi
    kill -0 "${pids[-1]}" 2>/dev/null || { cat "$work/accelcald.log" >&2; exit 1; }
    sleep 0.2
done
"$wizard" --bus "$bus" status

step "calib-wizard run --yes: the simulated person turns the board as the screen asks"
"$here/tests/emulator/emuctl" orient 1 1 1 >/dev/null # lying askew, in no pose yet
python3 "$here/tests/cli/play_person.py" -- \
    "$wizard" --bus "$bus" run --yes --poses 9 --seconds 2 --g "$gravity"

step "The calibration in use"
"$wizard" --bus "$bus" show

step "Against the emulated sensor's true S and O (which a correct calibration recovers)"
"$wizard" --bus "$bus" show --json | python3 -c '
import json, sys
shown = json.load(sys.stdin)
truth = json.load(open(sys.argv[1]))
ds = max(abs(shown["S"][i][j] - truth["S_true"][i][j]) for i in range(3) for j in range(3))
do = max(abs(shown["O"][i] - truth["O_true"][i]) for i in range(3))
print("  largest error in S: %.5f (%.3f %%)" % (ds, 100 * ds))
print("  largest error in O: %.5f m/s^2 (%.2f mg)" % (do, do / 9.80665e-3))
' "$ACCELCAL_EMU_TRUTH"

step "Corrected readings: the board lies flat, so |a| should be g = $gravity m/s^2"
"$here/tests/emulator/emuctl" orient 0 0 1 >/dev/null
"$wizard" --bus "$bus" watch --count 20

step "Done; cleaning up"
