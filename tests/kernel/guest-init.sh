#!/bin/busybox sh
# SPDX-License-Identifier: LGPL-2.1-or-later
#
# /init of the kernel rig's initramfs (static busybox + the 9p modules).
# It mounts the host's / (shared read-only over 9p), gives it this guest's
# /proc, /sys, /dev and fresh /tmp and /run, runs the job named on the kernel
# command line (accelcal.job=PATH, a host path) chrooted there, prints
# "ACCELCAL-RIG: exit N" on the console and powers off.

/bin/busybox --install -s /bin
export PATH=/bin:/sbin

mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t devtmpfs devtmpfs /dev

finish() {
    echo "ACCELCAL-RIG: exit $1"
    sync
    poweroff -f
}

# Modules in `modprobe --show-depends` order, written by make-initramfs.sh.
while read -r module; do
    insmod "/lib/modules/$module" || finish 90
done </lib/modules/load-order

job=
keep=
for arg in $(cat /proc/cmdline); do
    case "$arg" in
    accelcal.job=*) job=${arg#accelcal.job=} ;;
    accelcal.keep=*) keep=${arg#accelcal.keep=} ;;
    esac
done
[ -n "$job" ] || { echo "guest-init: no accelcal.job= on the command line"; finish 91; }

mkdir -p /host
mount -t 9p -o trans=virtio,version=9p2000.L,cache=loose,msize=262144,ro host /host ||
    finish 92
mount -o bind /proc /host/proc
mount -o bind /sys /host/sys
mount -o bind /dev /host/dev
mkdir -p /host/dev/pts /host/dev/shm
mount -t devpts devpts /host/dev/pts
mount -t tmpfs tmpfs /host/dev/shm
# A second view of the host's / without the tmpfs below, for the host
# paths under /tmp or /run that the job needs (accelcal.keep=A:B:...).
mkdir -p /hostview
mount -o bind /host /hostview
mount -t tmpfs tmpfs /host/tmp
mount -t tmpfs tmpfs /host/run
IFS_SAVED=$IFS
IFS=:
for path in $keep; do
    mkdir -p "/host$path" && mount -o bind "/hostview$path" "/host$path" || finish 93
done
IFS=$IFS_SAVED
ip link set lo up 2>/dev/null
echo "guest-init: host mounted after $(cut -d ' ' -f 1 /proc/uptime) s, running $job"

chroot /host /bin/sh "$job"
status=$?
echo "guest-init: job finished after $(cut -d ' ' -f 1 /proc/uptime) s"
finish $status
