#!/bin/bash
# SPDX-License-Identifier: LGPL-2.1-or-later
#
# The README's quick start, on a fresh Debian 12 machine, as root:
#   scripts/quickstart.sh demo   install, build, calibrate the emulated MPU6050, stream readings
#   scripts/quickstart.sh test   install, build, run every test suite
#
# It installs only Debian packages (the lists in scripts/deps/: `demo` the
# ones the demo needs, `test` all of them), builds in the clone (`demo` in
# ./build; `test` in ./build-asan, ./build-arm64 and ./build-fuzz, and the
# package in a temporary copy), and never touches the host's /etc, /sys or
# system bus: the demo and the tests run in a private mount namespace with a
# private dbus-daemon.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"
build=${ACCELCAL_BUILD_DIR:-build}
jobs=${ACCELCAL_JOBS:-$(nproc)}
# Integration tests spend most of their time waiting on the emulated sensor's
# clock (natively, the unit, integration and real-data suites: 1:40 of CPU
# in 9:47 run four at a time), and each has its own mount namespace, bus, store
# and socket: eight side by side still leave the two cores half idle, and the
# longest modules run as shards (tests/support/pytest_shard.py).
test_processes=${ACCELCAL_TEST_PROCESSES:-6}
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
        # A unity build (eight sources to a translation unit): Eigen, fmt,
        # nlohmann/json and GoogleTest are parsed once per eight files, not
        # per file, which halves the build (7:25 to 4:05 on two idle cores,
        # docs/benchmarks.md "## ci").  What it cannot see, a source that
        # does not include what it uses, the package build still sees: it
        # compiles the daemon, the CLI and the library file by file.
        meson setup "$build" --prefix=/usr --sysconfdir=/etc --localstatedir=/var \
            -Dc_args=-g1 -Dcpp_args=-g1 -Dunity=on -Dunity_size=8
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

# The CPU time (user + system, in seconds) of the children of this shell
# (or lane) that have ended, into $cpu_now: on two cores the run's length
# is its CPU time, so each step says how much it used beside how long it
# took.  Read from /proc, not `times`, which would run in a subshell here.
clk_tck=$(getconf CLK_TCK)
children_cpu() {
    local stat fields
    read -r stat <"/proc/$BASHPID/stat"
    read -ra fields <<<"${stat##*) }"
    cpu_now=$(((fields[13] + fields[14]) / clk_tck))
}

cpu_text() {  # cpu_text SECONDS
    printf 'CPU %d:%02d' $(($1 / 60)) $(($1 % 60))
}

record() {  # record NAME SECONDS EXIT-STATUS [CPU-SECONDS]
    local result=ok cpu=
    [ "$3" = 0 ] || { result="FAILED (exit $3)"; failed=1; }
    [ -z "${4:-}" ] || cpu=$(cpu_text "$4")
    steps+=("$(printf '%-52s %4d:%02d  %-9s %s' "$1" $(($2 / 60)) $(($2 % 60)) "$cpu" "$result")")
    echo "quickstart: === $1: $result after $2 s (at $((SECONDS - t0)) s)"
}

step() {  # step NAME COMMAND...: runs in the foreground
    local name=$1 start=$SECONDS rc=0 cpu_now cpu_start
    shift
    children_cpu
    cpu_start=$cpu_now
    echo "quickstart: === $name"
    "$@" || rc=$?
    children_cpu
    record "$name" $((SECONDS - start)) $rc $((cpu_now - cpu_start))
    return 0
}

# A step in the background, at the lowest CPU priority: it soaks up the time
# the foreground tests leave idle (most integration tests wait on the
# emulated sensor's clock) without taking CPU from them when they need it.
# Its output goes to a log, printed when it is joined.
declare -A bg_pid=() bg_start=() bg_log=()
background() {  # background [--nice N] NAME COMMAND...
    local niceness=19
    if [ "$1" = --nice ]; then
        niceness=$2
        shift 2
    fi
    local name=$1
    shift
    bg_log[$name]=$(mktemp /tmp/accelcal-step.XXXXXX)
    bg_start[$name]=$SECONDS
    echo "quickstart: === $name (in the background, nice $niceness)"
    (
        renice -n "$niceness" -p "$BASHPID" >/dev/null
        "$@"
    ) >"${bg_log[$name]}" 2>&1 &
    bg_pid[$name]=$!
}

# The steps inside a background lane, timed like the others: each adds its
# line to a file that the summary prints under the lane.  A failed step
# fails its lane, and the lane goes on with the next.
lane_steps=
lane_step() {  # lane_step NAME COMMAND...
    local name=$1 start=$SECONDS rc=0 result=ok took cpu_now cpu_start cpu
    shift
    children_cpu
    cpu_start=$cpu_now
    echo "quickstart: --- $name"
    "$@" || rc=$?
    took=$((SECONDS - start))
    children_cpu
    cpu=$(cpu_text $((cpu_now - cpu_start)))
    [ $rc = 0 ] || result="FAILED (exit $rc)"
    printf '    %-50s %4d:%02d  %-9s %s, ended at %d:%02d\n' "$name" $((took / 60)) $((took % 60)) \
        "$cpu" "$result" $(((SECONDS - t0) / 60)) $(((SECONDS - t0) % 60)) >>"$lane_steps"
    echo "quickstart: --- $name: $result after $took s"
    return $rc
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
# Two cores and four builds: the builds set the length of the run, so each
# program is compiled once, where it runs.  The host's one build is the
# sanitized one (ASan, UBSan, LSan; build-asan, scripts/sanitize.sh): every
# host suite runs its programs, the booted guests' too, and the product's
# optimized build is the package's own (dpkg-buildpackage, file by file at
# -O2 with Debian's flags; the packaging suite fails on any compiler warning
# in it, as -Werror would).  The unit and integration suites run with
# ../shared hidden, as a source package's build has no ../shared.  The lanes:
#   sanitized:  the ASan build, first what the packaging and system suites
#               run (the daemon, the stream harness, the rig's chip module),
#               then the rest; then the unit + integration suites;
#   packaging:  once the first part is built: dpkg-buildpackage, lintian,
#               then the booted system;
#   rigs:       (the foreground) once the build is done: the real-data and
#               kernel suites (the real driver under QEMU);
#   boards:     after the ASan build, the arm64 unit programs under
#               qemu-user (armhf too with ACCELCAL_BOARDS="arm64 armhf");
#   fuzzers:    once the package is built, beside the system suite.
# Every lane writes its own meson log (--logbase), and no lane rebuilds
# (--no-rebuild): each build dir is built by one step only.
asan=${ACCELCAL_ASAN_BUILD_DIR:-build-asan}
export ACCELCAL_ASAN_BUILD_DIR=$asan

wait_for() {  # wait_for MARKER LANE-PID: until the file exists or the lane is gone
    while [ ! -e "$1" ] && kill -0 "$2" 2>/dev/null; do sleep 5; done
    [ -e "$1" ]
}

# Beside the sanitized suites' six: two at a time, each guest a core.
rig_tests() {
    # Through sanitize.sh, for its sanitizer options (UBSan fatal) and its
    # search of the logs for reports: these suites run build-asan's programs.
    ACCELCAL_ASAN_BUILD_DIR=$asan ACCELCAL_TEST_PROCESSES=$jobs \
        scripts/sanitize.sh --no-build --rigs
}

package_lane() {  # package_lane PACKAGING-BUILT-MARKER SANITIZED-LANE-PID PACKAGED-MARKER
    local rc=0
    wait_for "$1" "$2" || { : >"$3"; return 1; }
    # The system suite installs the .debs that packaging-deb leaves in
    # $asan/debs, and runs after it (tests/system/meson.build): never
    # those of an earlier run.  The package is built with line tables only
    # (-g1, as every other build here) instead of dpkg's full -g: the tests
    # check its contents, scripts and behaviour, not its debug symbols, and
    # full debug information is a third of the compile.
    rm -rf "$asan/debs"
    DEB_CFLAGS_APPEND=-g1 DEB_CXXFLAGS_APPEND=-g1 \
        lane_step "packaging suite (dpkg-buildpackage, lintian)" \
        meson test -C "$asan" --no-rebuild --suite packaging \
        --print-errorlogs --num-processes "$jobs" --logbase packaging || rc=1
    : >"$3"
    lane_step "system suite (QEMU, systemd as PID 1)" \
        meson test -C "$asan" --no-rebuild --suite system \
        --print-errorlogs --num-processes "$jobs" --logbase system || rc=1
    return $rc
}

# The unit tests again, cross-built for a board (arm64, armhf) and run under
# qemu-user: catches byte-order, alignment and type-width assumptions
# (armhf: 32-bit long and pointers, and the 64-bit time_t that meson.build
# asks for).  Only the unit suite's programs are built (the daemon is
# checked natively and by the package builds), as one unity build without
# debug information and at -O1: qemu-user runs them, nobody debugs them
# there, and -O2's extra passes cost a fifth of the compile for programs that
# run for seconds (the unit logic at -O2 is the native build's).
cross_build() {
    local arch=$1 dir=build-$1 targets
    if [ ! -f "$dir/build.ninja" ]; then
        meson setup "$dir" --cross-file "cross/$arch.ini" -Dkernel-rig=disabled \
            -Dunity=on -Dunity_size=8 -Ddebug=false -Doptimization=1 >/dev/null || return 1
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

# The sanitized lane: the build, in two parts, then at once the unit and
# integration suites under g++'s ASan, UBSan and LSan.  It is the longest
# chain of the run, so it starts first.  The marker files tell the other
# lanes what is built.
sanitized_lane() {  # sanitized_lane PACKAGING-BUILT-MARKER ASAN-BUILT-MARKER
    local rc=0
    lane_step "build (ASan/UBSan): what the packaging suite runs" \
        scripts/sanitize.sh --build-only packaging system || rc=1
    : >"$1"
    lane_step "build (ASan/UBSan): the rest" \
        scripts/sanitize.sh --build-only unit integration real-data kernel || rc=1
    : >"$2"
    [ $rc = 0 ] || return 1
    lane_step "unit + integration suites under ASan/UBSan/LSan" scripts/sanitize.sh --no-build
}

# The boards' unit suites, after the sanitized build (two builds at once
# would only slow both): each as soon as it is built.  On every change,
# arm64 (issue 10); ACCELCAL_BOARDS="arm64 armhf" adds the 32-bit board
# (5:42 more of a two-core machine's run, docs/benchmarks.md "## ci"), as
# docs/embedded.md says.
boards=${ACCELCAL_BOARDS:-arm64}
boards_lane() {  # boards_lane ASAN-BUILT-MARKER LANE-PID
    local rc=0 arch
    wait_for "$1" "$2" || true
    for arch in $boards; do
        lane_step "build ($arch, unit programs)" cross_build "$arch" &&
            lane_step "$arch unit suite (qemu-user)" cross_tests "$arch" || rc=1
    done
    return $rc
}

# The fuzzers (clang's libFuzzer, ASan, UBSan), once the package is built,
# beside the booted system and the boards: two at a time, each for a bounded time
# (docs/reliability.md has the long runs; every corpus is replayed by the
# unit suite under ASan too).
fuzz_lane() {  # fuzz_lane PACKAGED-MARKER LANE-PID
    wait_for "$1" "$2" || true
    # Both steps: scripts/fuzz.sh reconfigures a build to the level asked for.
    export ACCELCAL_FUZZ_OPTIMIZATION=0
    lane_step "build (fuzzers, clang, -O0)" scripts/fuzz.sh --build-only &&
        lane_step "fuzzers, $fuzz_seconds s each" scripts/fuzz.sh "$fuzz_seconds"
}
fuzz_seconds=15

run_test() {
    lane_steps=$(mktemp /tmp/accelcal-lane-steps.XXXXXX)
    # shellcheck disable=SC2046
    step "install packages (apt-get)" install_deps $(all_lists)
    step "format check (clang-format)" check_format
    # The sanitized lane says what it has built by creating these files, in
    # a directory of our own: a name in /tmp itself could be made by anyone.
    local markers packaging_built asan_built packaged sanitized
    markers=$(mktemp -d /tmp/accelcal-lanes.XXXXXX)
    packaging_built=$markers/packaging-built
    asan_built=$markers/asan-built
    packaged=$markers/packaged
    background --nice 0 "sanitized build and suites" sanitized_lane "$packaging_built" "$asan_built"
    sanitized=${bg_pid[sanitized build and suites]}
    background --nice 0 "packaging and system suites" package_lane "$packaging_built" "$sanitized" \
        "$packaged"
    background "boards ($boards)" boards_lane "$asan_built" "$sanitized"
    background "fuzzers" fuzz_lane "$packaged" "${bg_pid[packaging and system suites]}"
    wait_for "$asan_built" "$sanitized" || true
    step "real-data and kernel suites (ASan build)" rig_tests
    join "sanitized build and suites"
    join "packaging and system suites"
    join "boards ($boards)"
    join "fuzzers"
    rm -rf "$markers"
    # One closing line for every test.  A test that skips here (root,
    # namespaces and QEMU are all available) has tested nothing, so a skip
    # counts as a failure, and so does a lane whose log is missing.
    local failures
    failures=$(mktemp)
    step "summary of every test log" python3 scripts/test-summary.py --failures "$failures" \
        "$asan/meson-logs/rigs.json" "$asan/meson-logs/packaging.json" \
        "$asan/meson-logs/system.json" "$asan/meson-logs/sanitize.json" \
        $(for arch in $boards; do echo "build-$arch/meson-logs/cross-$arch.json"; done)
    echo
    echo "quickstart: step times (min:s; background steps overlap the others)"
    printf '  %s\n' "${steps[@]}"
    echo "  inside the background lanes:"
    cat "$lane_steps"
    rm -f "$lane_steps"
    local cpu_now
    children_cpu
    printf '  %-52s %4d:%02d  %s\n' "total" $(((SECONDS - t0) / 60)) $(((SECONDS - t0) % 60)) \
        "$(cpu_text "$cpu_now")"
    # Last, so that a log cut to its tail still says why.
    if [ -s "$failures" ]; then
        echo
        echo "quickstart: what the failed tests printed last:"
        cat "$failures"
    fi
    rm -f "$failures"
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
