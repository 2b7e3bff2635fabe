#!/bin/bash
# SPDX-License-Identifier: LGPL-2.1-or-later
#
# Boot the system rig: Debian's stock kernel under QEMU (KVM when it works
# here, else TCG), systemd as PID 1 on an overlay of the host's / (read-only
# over 9p) under the guest's own disk, and run COMMAND as a service of that
# system (docs/system-rig.md).  The exit status is COMMAND's.
#
# usage: run-system.sh --work DIR --name NAME --disk IMAGE [--new-disk] [--timeout S] -- COMMAND [ARG...]
#
# --new-disk makes IMAGE an empty ext4 file system first: the guest's
# changes (the installed packages, the calibration) live there, so a second
# run on the same IMAGE is a reboot of the same system.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
work=
name=
disk=
new_disk=0
timeout=600
usage() { sed -n 's/^# usage: //p' "$0" >&2; exit 2; }
while [ $# -gt 0 ]; do
    case "$1" in
    --work) work=$2; shift 2 ;;
    --name) name=$2; shift 2 ;;
    --disk) disk=$2; shift 2 ;;
    --new-disk) new_disk=1; shift ;;
    --timeout) timeout=$2; shift 2 ;;
    --) shift; break ;;
    *) usage ;;
    esac
done
[ -n "$work" ] && [ -n "$name" ] && [ -n "$disk" ] && [ $# -gt 0 ] || usage

if [ "$new_disk" = 1 ]; then
    rm -f "$disk"
    truncate -s 2G "$disk"
    mkfs.ext4 -q -F -E lazy_itable_init=1,lazy_journal_init=1 "$disk"
fi

# mitigations=off: the guest is a scratch VM running only the tests, and the
# kernel's side-channel defences are not what is tested (under TCG's AMD
# qemu64 CPU few are on: the gain was within the noise, docs/system-rig.md).
exec "$here/../kernel/run-rig.sh" --work "$work" --name "$name" --timeout "$timeout" \
    --accel auto --memory 1024 --init "$here/system-init.sh" \
    --module virtio_blk --module crc32c_generic --module ext4 --module overlay --disk "$disk" \
    --append "mitigations=off systemd.unit=accelcal-rig.target systemd.show_status=0 ${ACCELCAL_SYSTEM_DEBUG:+loglevel=6 systemd.log_target=kmsg} accelcal.units=$here/units" \
    -- "$@"
