#!/bin/bash
# SPDX-License-Identifier: LGPL-2.1-or-later
#
# The whole test suite (unit + integration) built with g++'s AddressSanitizer
# and UndefinedBehaviorSanitizer.  Any sanitizer report fails the run: UBSan
# is made fatal (halt_on_error), ASan is fatal by nature, LeakSanitizer runs
# at every exit, and the test logs are searched for reports afterwards in
# case a test swallowed a child's exit status.
#   scripts/sanitize.sh [MESON-TEST-ARGS...]     e.g. scripts/sanitize.sh bus-dbus-api
#   scripts/sanitize.sh --build-only [SUITE...]  only build what those suites run
#                                                (default: unit integration)
#   scripts/sanitize.sh --no-build [ARGS...]     only test what is built
#   scripts/sanitize.sh --no-build --rigs [ARGS...]
#                        the real-data and kernel suites instead (the
#                        recordings in ../shared and the real driver under
#                        QEMU, whose guests run this build's programs too),
#                        with the same options and the same search for reports
# Build dir: build-asan (ACCELCAL_ASAN_BUILD_DIR overrides).  CI's only host
# build: its other suites (packaging, system, kernel, real-data) run the
# programs of this build too (scripts/quickstart.sh), while the optimized
# build of the product is the package's own.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

do_build=1 do_test=1 suites=(unit integration)
case "${1:-}" in
--build-only)
    do_test=0
    shift
    [ $# = 0 ] || suites=("$@")
    ;;
--no-build) do_build=0; shift ;;
esac
logbase=sanitize
if [ "${1:-}" = --rigs ]; then
    shift
    suites=(real-data kernel)
    logbase=rigs
fi

dir=${ACCELCAL_ASAN_BUILD_DIR:-build-asan}
if [ ! -f "$dir/build.ninja" ]; then
    # b_lundef=false: the sanitizer runtimes resolve symbols at load time.
    # unity=on: each library compiles as a few translation units (eight
    # sources each), so its headers are parsed once, as in the native build.
    # -O1, as the sanitizers' own documentation advises: at -O0 Eigen's
    # expression templates are not inlined and the property tests take 6 to 10
    # times longer (wizard-no-stall 211 s against 32 s), while -O1 keeps the
    # stack traces readable and finds the same faults.
    # -g1: the line tables the sanitizers' stack traces need, without the
    # full debug information that costs a third of the compile time.
    # The kernel rig's guests run this build's daemon and CLI (the host's /
    # over 9p), so the real driver's path is sanitized too; without the
    # kernel's headers the rig's chip module is not built (kernel-rig=auto).
    # -fno-sanitize=alignment,null: UBSan's checks of every pointer's
    # alignment and non-nullness at each access are half the compile time of
    # the Eigen-heavy units (the fit's first unit: 68 s, 32 s without them,
    # docs/benchmarks.md "## ci").  A null dereference still fails a test
    # here (ASan reports the SEGV), the fuzzers keep both checks (clang's
    # full UBSan, scripts/fuzz.sh), and the rest of UBSan (overflow, shifts,
    # bounds, enum and bool values, vptr, float casts...) stays.
    local_ubsan="-fno-sanitize=alignment,null"
    meson setup "$dir" --prefix=/usr --sysconfdir=/etc --localstatedir=/var \
        -Db_sanitize=address,undefined -Db_lundef=false -Ddebug=true -Doptimization=1 \
        -Dc_args="-g1 $local_ubsan" -Dcpp_args="-g1 $local_ubsan" -Dc_link_args="$local_ubsan" \
        -Dcpp_link_args="$local_ubsan" -Dkernel-rig=auto -Dunity=on -Dunity_size=8 >/dev/null
fi
if [ $do_build = 1 ]; then
    # What the suites run, not the benchmarks.
    targets=$(scripts/suite-targets.py "$dir" "${suites[@]}")
    # shellcheck disable=SC2086
    ninja -C "$dir" -j"${ACCELCAL_JOBS:-$(nproc)}" $targets
fi
[ $do_test = 1 ] || exit 0

# Children of the tests (accelcald, calib-wizard, the stream harness) inherit
# these.  abort_on_error leaves a core-like exit that no caller mistakes for
# success; log_path keeps each report even when a test only checks an exit
# code or a daemon's stderr goes to a file.
reports=$(mktemp -d /tmp/accelcal-sanitize.XXXXXX)
chmod 1777 "$reports"   # tests run children as 'nobody' too
export ASAN_OPTIONS="abort_on_error=1:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1:log_path=$reports/asan"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:log_path=$reports/ubsan"

# The unit and integration suites never read the recordings in ../shared
# (suite real-data does, and a source package has no ../shared): as root,
# they run with an empty directory over it, so a test that reaches for it
# fails here (tests/packaging/test_self_contained.py checks the same of the
# package build's selection, statically).
hide_shared=()
shared=$(cd .. && pwd)/shared
if [ $logbase = sanitize ] && [ "$(id -u)" = 0 ] && [ -d "$shared" ]; then
    hide_shared=(unshare --mount --propagation private -- sh -c \
        'mount -t tmpfs -o ro,mode=0755 accelcal-no-shared "$0" && exec "$@"' "$shared")
fi
suite_args=()
for suite in "${suites[@]}"; do suite_args+=(--suite "$suite"); done
rc=0
"${hide_shared[@]}" meson test -C "$dir" "${suite_args[@]}" --print-errorlogs \
    --no-rebuild --num-processes "${ACCELCAL_TEST_PROCESSES:-4}" --logbase $logbase \
    -t "${ACCELCAL_TIMEOUT_MULTIPLIER:-3}" "$@" || rc=$?

found=0
for f in "$reports"/*; do
    [ -e "$f" ] || continue
    found=1
    echo "sanitize: report in $f:" >&2
    cat "$f" >&2
done
if grep -lE '^(SUMMARY: (Address|Undefined|Leak)Sanitizer|.*runtime error:)' \
        "$dir/meson-logs/$logbase.txt" >/dev/null 2>&1; then
    echo "sanitize: sanitizer output in $dir/meson-logs/$logbase.txt" >&2
    found=1
fi
rm -rf "$reports"
if [ $found -ne 0 ]; then
    echo "sanitize: FAILED: sanitizer reports above" >&2
    exit 1
fi
[ $rc -eq 0 ] || echo "sanitize: meson test failed (exit $rc)" >&2
exit $rc
