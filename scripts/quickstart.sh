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
    local wanted missing=()
    wanted=$(sed -e 's/#.*//' -e '/^[[:space:]]*$/d' scripts/deps/*.txt | sort -u)
    for pkg in $wanted; do
        dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q 'install ok installed' ||
            missing+=("$pkg")
    done
    if [ ${#missing[@]} -gt 0 ]; then
        echo "quickstart: installing ${missing[*]}"
        apt-get update -qq
        DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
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
    # A suite that skips on CI (root, namespaces, QEMU all available) has
    # tested nothing: count skips as failures.
    python3 scripts/test-summary.py "$build/meson-logs/testlog.json" || rc=1
    return $rc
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
    run_tests
    ;;
*)
    echo "usage: $0 demo|test" >&2
    exit 2
    ;;
esac
