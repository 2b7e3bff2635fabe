#!/bin/bash
# SPDX-License-Identifier: LGPL-2.1-or-later
#
# The meson test `system`: boots the system rig on a new disk and runs the
# guest tests there (docs/system-rig.md).  Whatever it needs and does not
# find fails it with one sentence: in CI, as root, it never skips.
#
# usage: system-tests.sh RUN-SYSTEM WORK-DIR
set -uo pipefail

run_system=$1
work=$2
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
guest_runner=$here/../kernel/guest/rig_test.py

fail() { echo "system rig: FAILED, $*" >&2; exit 1; }
[ "$(id -u)" = 0 ] || fail "it must run as root (QEMU's 9p export of / reads every file)."
[ -n "${ACCELCAL_CHIP_MODULE:-}" ] ||
    fail "no Debian kernel with headers to build the chip module (install scripts/deps/kernel.txt)."
ls "${ACCELCAL_DEB_DIR:?}"/accelcal_*.deb >/dev/null 2>&1 ||
    fail "no .debs in $ACCELCAL_DEB_DIR: run the packaging suite first (packaging-deb leaves them there)."
for tool in qemu-system-x86_64 mkfs.ext4 nsenter; do
    command -v "$tool" >/dev/null || fail "$tool is not installed (scripts/deps/system.txt)."
done

mkdir -p "$work"
boot() {  # boot NAME [--new-disk] -- TEST-MODULE...
    local name=$1 rc
    shift
    "$run_system" --work "$work" --name "$name" --disk "$work/disk.img" "$@"
    rc=$?
    [ "$rc" != 77 ] || fail "QEMU or the kernel is missing (see above)."
    return "$rc"
}
rc=0
# The timeouts only catch a hung guest: about four times the slowest boot
# seen under a loaded host (docs/system-rig.md, "Time"), never a verdict on
# its speed.
boot first --new-disk --timeout 1800 -- env PYTHONPATH="$here/guest" \
    python3 "$guest_runner" test_install test_hotplug test_sandbox test_socket test_calibrate \
    test_watchdog test_upgrade || rc=1
# A reboot of the same system: a second boot on the first one's disk.
if [ "$rc" = 0 ]; then
    boot second --timeout 900 -- env PYTHONPATH="$here/guest" \
        python3 "$guest_runner" test_persist test_purge || rc=1
fi
exit $rc
