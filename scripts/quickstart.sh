#!/bin/bash
# SPDX-License-Identifier: LGPL-2.1-or-later
#
# The README's quick start, on a fresh Debian 12 machine, as root:
#   scripts/quickstart.sh demo   install, build, calibrate the emulated MPU6050, stream readings
#   scripts/quickstart.sh test   install, build, run every test suite
#
# It installs only Debian packages (the lists in scripts/deps/), builds in
# ./build, and never touches the host's /etc, /sys or system bus: the demo and
# the tests run in a private mount namespace with a private dbus-daemon.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"
build=${ACCELCAL_BUILD_DIR:-build}

die() { echo "quickstart: $*" >&2; exit 1; }

install_deps() {
    [ "$(id -u)" = 0 ] || die "run as root (it installs packages and makes a mount namespace)"
    local wanted missing=() arch
    wanted=$(sed -e 's/#.*//' -e '/^[[:space:]]*$/d' scripts/deps/*.txt | sort -u)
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

build() {
    if [ ! -f "$build/build.ninja" ]; then
        meson setup "$build" --prefix=/usr --sysconfdir=/etc --localstatedir=/var
    fi
    meson compile -C "$build"
}

check_format() {
    local files
    files=$(git ls-files '*.cpp' '*.h' '*.c' 2>/dev/null || true)
    [ -n "$files" ] || return 0
    # shellcheck disable=SC2086
    clang-format --dry-run --Werror $files
}

run_tests() {
    local suites=(unit integration packaging kernel)
    local args=()
    for s in "${suites[@]}"; do args+=(--suite "$s"); done
    local rc=0
    meson test -C "$build" "${args[@]}" --print-errorlogs --num-processes 2 || rc=$?
    return $rc
}

# The unit tests again, cross-built for a board (arm64, armhf) and run under
# qemu-user: catches byte-order, alignment and type-width assumptions
# (armhf: 32-bit long and pointers, and the 64-bit time_t that meson.build
# asks for).
run_cross_tests() {
    local arch=$1 dir=build-$1
    if [ ! -f "$dir/build.ninja" ]; then
        meson setup "$dir" --cross-file "cross/$arch.ini" -Dkernel-rig=disabled
    fi
    meson compile -C "$dir"
    meson test -C "$dir" --suite unit --print-errorlogs --num-processes 2 \
        --logbase "cross-$arch"
}

case "${1:-}" in
demo)
    install_deps
    build
    exec scripts/demo.sh "$build"
    ;;
test)
    install_deps
    check_format
    build
    rc=0
    run_tests || rc=1
    run_cross_tests arm64 || rc=1
    run_cross_tests armhf || rc=1
    # The unit and integration suites again under g++'s ASan, UBSan and
    # LSan: the daemon, the CLI and the stream harness the integration tests
    # start are the sanitized builds (the kernel rig boots its own guest and
    # stays native).
    scripts/sanitize.sh || rc=1
    # Every parser fuzzed for a bounded time (docs/reliability.md has the
    # long runs).
    scripts/fuzz.sh 30 || rc=1
    # One closing line for everything.  A test that skips here (root,
    # namespaces and QEMU are all available) has tested nothing, so a skip
    # counts as a failure.
    python3 scripts/test-summary.py "$build/meson-logs/testlog.json" \
        build-arm64/meson-logs/cross-arm64.json build-armhf/meson-logs/cross-armhf.json \
        build-asan/meson-logs/sanitize.json || rc=1
    exit $rc
    ;;
*)
    echo "usage: $0 demo|test" >&2
    exit 2
    ;;
esac
