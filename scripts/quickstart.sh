#!/bin/bash
# SPDX-License-Identifier: LGPL-2.1-or-later
#
# The README's quick start, on a fresh Debian 12 machine, as root:
#   scripts/quickstart.sh demo   install, build, calibrate the emulated MPU6050, stream readings
#   scripts/quickstart.sh test   install, build, run every test suite
#
# It installs only Debian packages (the lists in scripts/deps/: `demo` the
# ones the demo needs, `test` all of them), builds in ./build, and never
# touches the host's /etc, /sys or system bus: the demo and the tests run in a
# private mount namespace with a private dbus-daemon.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"
build=${ACCELCAL_BUILD_DIR:-build}
jobs=${ACCELCAL_JOBS:-$(nproc)}
# Integration tests spend most of their time waiting on the emulated sensor's
# clock (cli-interactive: 10 s of CPU in 147 s), and each has its own mount
# namespace, bus, store and socket: four side by side keep two cores busy
# without starving the sensor's timing.
test_processes=${ACCELCAL_TEST_PROCESSES:-4}
export ACCELCAL_TEST_PROCESSES=$test_processes

die() { echo "quickstart: $*" >&2; exit 1; }

# What the demo needs: the compilers and libraries of the build (GoogleTest
# too: meson looks for the tests' dependencies when it configures), the
# emulated sensor and a private D-Bus.  Not the kernel rig, the cross toolchains, clang or the
# packaging tools: those are for `test` only.
demo_lists=(base fit capture sensor stream bus cli)

install_deps() {
    [ "$(id -u)" = 0 ] || die "run as root (it installs packages and makes a mount namespace)"
    local wanted missing=() arch list files=()
    for list in "$@"; do files+=("scripts/deps/$list.txt"); done
    wanted=$(sed -e 's/#.*//' -e '/^[[:space:]]*$/d' "${files[@]}" | sort -u)
    # Cross-build dependencies are named pkg:arch; their architecture must be
    # known to dpkg before apt-get update.
    for arch in $(printf '%s\n' $wanted | sed -n 's/.*:\([a-z0-9]*\)$/\1/p' | sort -u); do
        dpkg --print-foreign-architectures | grep -qx "$arch" || dpkg --add-architecture "$arch"
    done
    for pkg in $wanted; do
        dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q 'install ok installed' ||
            missing+=("$pkg")
    done
    if [ ${#missing[@]} -gt 0 ]; then
        echo "quickstart: installing ${missing[*]}"
        apt-get -o DPkg::Lock::Timeout=600 update -qq
        DEBIAN_FRONTEND=noninteractive apt-get -o DPkg::Lock::Timeout=600 install -y -qq \
            --no-install-recommends \
            "${missing[@]}" >/dev/null
    fi
}

all_lists() {
    local f
    for f in scripts/deps/*.txt; do basename "$f" .txt; done
}

# meson decides at configure time what there is to build (the kernel rig's
# chip module needs the kernel headers, which only `test` installs), so the
# build remembers which dependency lists it was configured with, and a build
# configured with fewer (`demo` first, then `test`) is configured again.
setup_native() {  # setup_native LIST...
    local stamp=$build/quickstart-deps.txt lists="$*"
    if [ ! -f "$build/build.ninja" ]; then
        # -g1: line tables and function names only, enough for a backtrace
        # of a failing test; full debug information (meson's default -g) is
        # a third of the compile time of the Eigen-heavy files here, and
        # neither the demo nor CI runs a debugger.
        meson setup "$build" --prefix=/usr --sysconfdir=/etc --localstatedir=/var \
            -Dc_args=-g1 -Dcpp_args=-g1
    elif [ "$(cat "$stamp" 2>/dev/null)" != "$lists" ]; then
        echo "quickstart: $build was configured with other packages installed: configuring again"
        meson setup --reconfigure "$build" >/dev/null
    fi
    echo "$lists" >"$stamp"
}

build() {  # build LIST... [-- TARGET...]: every target by default
    local lists=()
    while [ $# -gt 0 ] && [ "$1" != -- ]; do lists+=("$1"); shift; done
    [ $# -gt 0 ] && shift
    setup_native "${lists[@]}"
    meson compile -C "$build" -j "$jobs" "$@"
}

check_format() {
    local files
    files=$(git ls-files '*.cpp' '*.h' '*.c' 2>/dev/null || true)
    [ -n "$files" ] || return 0
    # shellcheck disable=SC2086
    clang-format --dry-run --Werror $files
}

# --- step timing --------------------------------------------------------------
# Every step of `test` is timed, and the summary at the end lists them all, so
# that a growing suite shows where the time goes.  A step that fails does not
# stop the others: the run reports everything, then fails.
steps=()
failed=0
t0=$SECONDS

record() {  # record NAME SECONDS EXIT-STATUS
    local result=ok
    [ "$3" = 0 ] || { result="FAILED (exit $3)"; failed=1; }
    steps+=("$(printf '%-52s %4d:%02d  %s' "$1" $(($2 / 60)) $(($2 % 60)) "$result")")
    echo "quickstart: === $1: $result after $2 s (at $((SECONDS - t0)) s)"
}

step() {  # step NAME COMMAND...: runs in the foreground
    local name=$1 start=$SECONDS rc=0
    shift
    echo "quickstart: === $name"
    "$@" || rc=$?
    record "$name" $((SECONDS - start)) $rc
    return 0
}

# A step in the background, at the lowest CPU priority: it soaks up the time
# the foreground tests leave idle (most integration tests wait on the
# emulated sensor's clock) without taking CPU from them when they need it.
# Its output goes to a log, printed when it is joined.
declare -A bg_pid=() bg_start=() bg_log=()
background() {  # background NAME COMMAND...
    local name=$1
    shift
    bg_log[$name]=$(mktemp /tmp/accelcal-step.XXXXXX)
    bg_start[$name]=$SECONDS
    echo "quickstart: === $name (in the background, nice 19)"
    (
        renice -n 19 -p "$BASHPID" >/dev/null
        "$@"
    ) >"${bg_log[$name]}" 2>&1 &
    bg_pid[$name]=$!
}

join() {  # join NAME: waits for a background step and records it
    local name=$1 rc=0
    wait "${bg_pid[$name]}" || rc=$?
    echo "quickstart: --- output of $name:"
    cat "${bg_log[$name]}"
    rm -f "${bg_log[$name]}"
    record "$name (background)" $((SECONDS - bg_start[$name])) $rc
}

# --- the test run ---------------------------------------------------------------
# Most integration tests wait on the emulated sensor's clock, so they run
# four at a time, longest first (their `priority:`), and the run is laid out
# in lanes: the native suites in the foreground, while the system suites
# (the .deb build, the kernel rig) and the next builds use the idle CPU at a
# lower priority; then the sanitized suites in the foreground while the cross
# and fuzzing builds run beside them.  Every lane writes its own meson log
# (--logbase), and no lane rebuilds (--no-rebuild): each build dir is built
# by one step only.
native_tests() {
    meson test -C "$build" --no-rebuild --suite unit --suite integration --suite real-data \
        --print-errorlogs --num-processes "$test_processes" --logbase native
}

system_tests() {
    # The system suite installs the .debs that packaging-deb leaves in
    # $build/debs, and runs after it (tests/system/meson.build): never
    # those of an earlier run.
    rm -rf "$build/debs"
    meson test -C "$build" --no-rebuild --suite packaging --suite kernel --suite system \
        --print-errorlogs --num-processes "$jobs" --logbase system
}

# The unit tests again, cross-built for a board (arm64, armhf) and run under
# qemu-user: catches byte-order, alignment and type-width assumptions
# (armhf: 32-bit long and pointers, and the 64-bit time_t that meson.build
# asks for).  Only the unit suite's programs are built (the daemon is
# checked natively and by the package builds), as one unity build without
# debug information: qemu-user runs them, nobody debugs them there.
cross_build() {
    local arch=$1 dir=build-$1 targets
    if [ ! -f "$dir/build.ninja" ]; then
        meson setup "$dir" --cross-file "cross/$arch.ini" -Dkernel-rig=disabled \
            -Dunity=on -Ddebug=false >/dev/null || return 1
    fi
    targets=$(scripts/suite-targets.py "$dir" unit) || return 1
    # shellcheck disable=SC2086
    ninja -C "$dir" -j "$jobs" $targets
}

# qemu-user runs a program several times slower than the host, and slower
# still while other lanes load the machine: the timeouts, set for the host,
# are stretched (a timeout is a hang detector, never a verdict on speed).
cross_tests() {
    local arch=$1 dir=build-$1
    meson test -C "$dir" --suite unit --no-rebuild --print-errorlogs \
        --num-processes "$jobs" --logbase "cross-$arch" --timeout-multiplier 4
}

later_builds() {
    local rc=0
    cross_build arm64 || rc=1
    cross_build armhf || rc=1
    scripts/fuzz.sh --build-only || rc=1
    return $rc
}

run_test() {
    # shellcheck disable=SC2046
    step "install packages (apt-get)" install_deps $(all_lists)
    step "format check (clang-format)" check_format
    # shellcheck disable=SC2046
    step "build (native)" build $(all_lists)
    background "packaging + kernel suites" system_tests
    background "build (ASan/UBSan)" scripts/sanitize.sh --build-only
    step "native unit, integration, real-data suites" native_tests
    join "build (ASan/UBSan)"
    background "builds: arm64, armhf (unit programs), fuzzers" later_builds
    # The unit and integration suites again under g++'s ASan, UBSan and
    # LSan: the daemon, the CLI and the stream harness the integration tests
    # start are the sanitized builds (the kernel rig boots its own guest and
    # stays native).
    step "unit + integration suites under ASan/UBSan/LSan" scripts/sanitize.sh --no-build
    join "packaging + kernel suites"
    join "builds: arm64, armhf (unit programs), fuzzers"
    step "arm64 unit suite (qemu-user)" cross_tests arm64
    step "armhf unit suite (qemu-user)" cross_tests armhf
    # Every parser fuzzed for a bounded time (docs/reliability.md has the
    # long runs), two at a time.
    step "fuzzers, 30 s each" scripts/fuzz.sh 30
    # One closing line for every test.  A test that skips here (root,
    # namespaces and QEMU are all available) has tested nothing, so a skip
    # counts as a failure, and so does a lane whose log is missing.
    step "summary of every test log" python3 scripts/test-summary.py \
        "$build/meson-logs/native.json" "$build/meson-logs/system.json" \
        build-arm64/meson-logs/cross-arm64.json build-armhf/meson-logs/cross-armhf.json \
        build-asan/meson-logs/sanitize.json
    echo
    echo "quickstart: step times (min:s; background steps overlap the others)"
    printf '  %s\n' "${steps[@]}"
    printf '  %-52s %4d:%02d\n' "total" $(((SECONDS - t0) / 60)) $(((SECONDS - t0) % 60))
    return $failed
}

case "${1:-}" in
demo)
    install_deps "${demo_lists[@]}"
    # Only what the demo runs: the daemon and the CLI (the emulated sensor is
    # a script), not the test programs.
    build "${demo_lists[@]}" -- accelcald calib-wizard
    exec scripts/demo.sh "$build"
    ;;
test)
    run_test
    ;;
*)
    echo "usage: $0 demo|test" >&2
    exit 2
    ;;
esac
