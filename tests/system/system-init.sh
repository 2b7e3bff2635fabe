#!/bin/busybox sh
# SPDX-License-Identifier: LGPL-2.1-or-later
#
# /init of the system rig's initramfs (static busybox + the 9p, virtio-blk,
# ext4 and overlay modules; made by tests/kernel/make-initramfs.sh).
# The root it hands to systemd is an overlay: the host's / read-only over
# 9p below, the guest's disk (/dev/vda, ext4, made by run-system.sh) above,
# so what the guest installs or writes lands on the disk and survives a
# reboot, and the host is never written.  It adds the rig's own units and
# switches root to systemd as PID 1 (docs/system-rig.md).

/bin/busybox --install -s /bin
export PATH=/bin:/sbin

mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t devtmpfs devtmpfs /dev

fail() {
    echo "system-init: $*"
    echo "ACCELCAL-RIG: exit 92"
    poweroff -f
}

# A module for a CPU feature this guest lacks (crc32c-intel under TCG) does
# not load; its generic twin (crc32c_generic) does the work, so go on: a
# missing module that matters fails the mounts below, which say so.
while read -r module; do
    insmod "/lib/modules/$module" 2>/dev/null || echo "system-init: $module not loaded"
done </lib/modules/load-order

units=
for arg in $(cat /proc/cmdline); do
    case "$arg" in
    accelcal.units=*) units=${arg#accelcal.units=} ;;
    esac
done
[ -n "$units" ] || fail "no accelcal.units= on the command line"

mkdir -p /lower /disk /root
mount -t 9p -o trans=virtio,version=9p2000.L,cache=loose,msize=262144,ro host /lower ||
    fail "cannot mount the host's / over 9p"
mount -t ext4 /dev/vda /disk || fail "cannot mount the guest's disk /dev/vda"
mkdir -p /disk/upper /disk/work
mount -t overlay overlay -o lowerdir=/lower,upperdir=/disk/upper,workdir=/disk/work /root ||
    fail "cannot mount the overlay root"

# The host's mounts, host name and console logins are not the guest's: no
# fstab (its disks are not here), and the rig's units, which boot
# accelcal-rig.target (systemd.unit= on the command line) instead of the
# host's default target.
: >/root/etc/fstab
# The host may be a container image: systemd would take /.dockerenv for a
# container manager's mark, and then ignore the kernel command line.
rm -f /root/.dockerenv
# A Docker image's policy-rc.d forbids maintainer scripts to start
# services (so the package's postinst could not start accelcald.socket):
# not a board's.
rm -f /root/usr/sbin/policy-rc.d
# No archive: apt resolves the packages' dependencies from what is
# installed, as on a board without sources, instead of parsing the host's
# package lists (minutes under emulation).
mount -t tmpfs tmpfs /root/var/lib/apt/lists && mkdir /root/var/lib/apt/lists/partial
# man-db's dpkg trigger rebuilds the whole manual index on every install:
# minutes under emulation, and not what is tested.
rm -f /root/var/lib/man-db/auto-update
# The host's PackageKit (a desktop's package GUI, not a board's): its apt
# hook calls it over D-Bus after every dpkg run, which D-Bus-activates
# packagekitd under emulation and waits up to 4 s for it (an install, an
# upgrade and a purge here).  The hook goes and the service is masked below.
rm -f /root/etc/apt/apt.conf.d/20packagekit
# The host's /tmp is not the guest's (systemd-tmpfiles would clean it
# through the overlay).
mount -t tmpfs -o mode=1777 tmpfs /root/tmp
# Host services that a sensor board's boot does not need and that cost
# 5-20 s each under software emulation (measured with systemd-analyze
# blame, docs/system-rig.md): masked.  journald, udevd and its coldplug,
# sysusers, tmpfiles and D-Bus, what accelcal relies on, all run.
for unit in systemd-timesyncd.service systemd-binfmt.service proc-sys-fs-binfmt_misc.automount \
    dev-hugepages.mount dev-mqueue.mount sys-kernel-debug.mount sys-kernel-tracing.mount \
    sys-fs-fuse-connections.mount sys-kernel-config.mount modprobe@.service \
    kmod-static-nodes.service systemd-modules-load.service systemd-random-seed.service \
    systemd-update-utmp.service systemd-pstore.service systemd-sysctl.service \
    systemd-remount-fs.service packagekit.service packagekit-offline-update.service; do
    ln -sf /dev/null "/root/etc/systemd/system/$unit"
done
# The host's generators too (every daemon-reload of the maintainer scripts
# runs them all: sysv turns the host's init scripts into units, fstab,
# getty, gpt-auto and the rest look for what a guest on an overlay does not
# have): 40 s of the suite's CPU (docs/system-rig.md "Time").  The rig
# boots to its own target, so only the debug generator, which reads the
# kernel's command line, stays.
mkdir -p /root/etc/systemd/system-generators
for generator in /root/lib/systemd/system-generators/*; do
    [ "${generator##*/}" = systemd-debug-generator ] ||
        ln -sf /dev/null "/root/etc/systemd/system-generators/${generator##*/}"
done
cp "/lower$units"/*.service "/lower$units"/*.target /root/etc/systemd/system/ ||
    fail "cannot install the rig's units from $units"

umount /proc /sys
mount --move /dev /root/dev 2>/dev/null || umount /dev
exec switch_root /root /lib/systemd/systemd
