#!/bin/bash
# SPDX-License-Identifier: LGPL-2.1-or-later
#
# The recorded crash-consistency run of docs/reliability.md: test_crash_save.py
# in WORKERS independent emulators (each its own device, bus, daemon and
# store) for ITERATIONS kills in total, then the sum of their figures.  The
# workers mostly wait for the emulated sensor, so they run side by side.
#   tests/reliability/crash-save-run.sh BUILD-DIR [ITERATIONS [WORKERS]]
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../.." && pwd)
build=$(cd "${1:?usage: crash-save-run.sh BUILD-DIR [ITERATIONS [WORKERS]]}" && pwd)
iterations=${2:-1000}
workers=${3:-10}
per=$(( (iterations + workers - 1) / workers ))
out=$(mktemp -d /tmp/accelcal-crash-run.XXXXXX)

export PYTHONDONTWRITEBYTECODE=1
export ACCELCALD=${ACCELCALD:-$build/daemon/service/accelcald}
export ACCELCAL_STORE_CHECK=${ACCELCAL_STORE_CHECK:-$build/tests/reliability/store-check}
export ACCELCAL_EMULATOR_DIR=$root/tests/emulator
export ACCELCAL_BUS_TESTS_DIR=$root/tests/bus
export RELIABILITY_CRASH_ITERATIONS=$per

start=$(date +%s)
pids=()
for w in $(seq 1 "$workers"); do
    RELIABILITY_CRASH_REPORT=$out/worker-$w.json RELIABILITY_CRASH_SEED=$w \
        "$root/tests/emulator/emulated-mpu6050" --seed "$w" -- \
        /usr/bin/python3 -m pytest -q -p no:cacheprovider "$here/test_crash_save.py" \
        >"$out/worker-$w.log" 2>&1 &
    pids+=($!)
done
rc=0
for p in "${pids[@]}"; do wait "$p" || rc=1; done
end=$(date +%s)

/usr/bin/python3 - "$out" "$workers" "$((end - start))" <<'PY'
import glob, json, sys
out, workers, seconds = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
total = {}
for path in glob.glob(out + "/worker-*.json"):
    for k, v in json.load(open(path)).items():
        if k in ("iterations", "old", "new", "acked"):
            total[k] = total.get(k, 0) + v
        elif k in ("temp_files_left", "save_latency_s", "max_delay_s"):
            total[k] = max(total.get(k, 0), v)
total["workers"] = workers
total["wall_s"] = seconds
print(json.dumps(total))
PY
[ $rc -eq 0 ] || echo "crash-save-run: a worker failed; logs in $out" >&2
echo "crash-save-run: logs and figures in $out" >&2
exit $rc
