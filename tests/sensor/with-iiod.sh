#!/bin/bash
# SPDX-License-Identifier: LGPL-2.1-or-later
# with-iiod.sh CMD ARGS... — run CMD with iiod serving this namespace's IIO
# devices on ip:127.0.0.1.  iiod binds *:30431 with no address option, so
# this runs in a private network namespace holding only lo (the caller uses
# unshare -n, inside emulated-mpu6050).
set -u
ip link set lo up || exit 1
iiod >/dev/null 2>&1 &
iiod_pid=$!
for _ in $(seq 100); do
    (echo >/dev/tcp/127.0.0.1/30431) 2>/dev/null && break
    sleep 0.05
done
"$@"
rc=$?
# iiod 0.24 ignores SIGTERM once a client has connected.
kill -KILL "$iiod_pid" 2>/dev/null
wait "$iiod_pid" 2>/dev/null
exit $rc
