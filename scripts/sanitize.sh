#!/bin/bash
# SPDX-License-Identifier: LGPL-2.1-or-later
#
# The whole test suite (unit + integration) built with g++'s AddressSanitizer
# and UndefinedBehaviorSanitizer.  Any sanitizer report fails the run: UBSan
# is made fatal (halt_on_error), ASan is fatal by nature, LeakSanitizer runs
# at every exit, and the test logs are searched for reports afterwards in
# case a test swallowed a child's exit status.
#   scripts/sanitize.sh [MESON-TEST-ARGS...]     e.g. scripts/sanitize.sh bus-dbus-api
# Build dir: build-asan (ACCELCAL_ASAN_BUILD_DIR overrides).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

dir=${ACCELCAL_ASAN_BUILD_DIR:-build-asan}
if [ ! -f "$dir/build.ninja" ]; then
    # b_lundef=false: the sanitizer runtimes resolve symbols at load time.
    # The kernel rig boots QEMU and gains nothing from a sanitized host.
    meson setup "$dir" --prefix=/usr --sysconfdir=/etc --localstatedir=/var \
        -Db_sanitize=address,undefined -Db_lundef=false -Dbuildtype=debug \
        -Dkernel-rig=disabled >/dev/null
fi
ninja -C "$dir" -j"${ACCELCAL_JOBS:-2}"

# Children of the tests (accelcald, calib-wizard, the stream harness) inherit
# these.  abort_on_error leaves a core-like exit that no caller mistakes for
# success; log_path keeps each report even when a test only checks an exit
# code or a daemon's stderr goes to a file.
reports=$(mktemp -d /tmp/accelcal-sanitize.XXXXXX)
chmod 1777 "$reports"   # tests run children as 'nobody' too
export ASAN_OPTIONS="abort_on_error=1:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1:log_path=$reports/asan"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:log_path=$reports/ubsan"

rc=0
meson test -C "$dir" --suite unit --suite integration --print-errorlogs \
    --num-processes "${ACCELCAL_JOBS:-2}" --logbase sanitize \
    -t "${ACCELCAL_TIMEOUT_MULTIPLIER:-3}" "$@" || rc=$?

found=0
for f in "$reports"/*; do
    [ -e "$f" ] || continue
    found=1
    echo "sanitize: report in $f:" >&2
    cat "$f" >&2
done
if grep -lE '^(SUMMARY: (Address|Undefined|Leak)Sanitizer|.*runtime error:)' \
        "$dir/meson-logs/sanitize.txt" >/dev/null 2>&1; then
    echo "sanitize: sanitizer output in $dir/meson-logs/sanitize.txt" >&2
    found=1
fi
rm -rf "$reports"
if [ $found -ne 0 ]; then
    echo "sanitize: FAILED: sanitizer reports above" >&2
    exit 1
fi
[ $rc -eq 0 ] || echo "sanitize: meson test failed (exit $rc)" >&2
exit $rc
