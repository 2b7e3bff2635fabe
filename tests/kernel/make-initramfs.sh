#!/bin/bash
# SPDX-License-Identifier: LGPL-2.1-or-later
#
# Build the kernel rig's initramfs: static busybox, guest-init.sh as /init and
# the modules that mounting the host over virtio-9p needs, in dependency order.
# Everything else (the driver, our chip, the programs under test) comes from
# the host's / over 9p.
#
# usage: make-initramfs.sh KERNEL_VERSION OUTPUT [INIT [MODULE...]]
#
# INIT (default guest-init.sh) becomes /init; it loads the 9p modules and
# MODULE... in the order written to /lib/modules/load-order.  The system rig
# (tests/system) gives its own /init and adds virtio-blk, ext4 and overlay.
set -euo pipefail

version=$1
output=$2
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
init=${3:-$here/guest-init.sh}
shift $(($# < 3 ? $# : 3))
busybox=/bin/busybox
modules=(virtio_pci 9pnet_virtio 9p "$@")

die() { echo "make-initramfs: $*" >&2; exit 1; }
[ -x "$busybox" ] || die "no $busybox: install busybox-static"
# The initramfs has no libc: busybox must be the static build.
if ldd "$busybox" >/dev/null 2>&1; then
    die "$busybox is dynamically linked: install busybox-static"
fi

root=$(mktemp -d)
trap 'rm -rf "$root"' EXIT
mkdir -p "$root"/{bin,sbin,dev,proc,sys,lib/modules}
cp "$busybox" "$root/bin/busybox"
install -m 0755 "$init" "$root/init"

# insmod lines, deduplicated in first-seen order.
for module in "${modules[@]}"; do
    modprobe -S "$version" --show-depends "$module"
done | awk '$1 == "insmod" && !seen[$2]++ { print $2 }' >"$root/order.tmp"
[ -s "$root/order.tmp" ] || die "no modules found for kernel $version"
while read -r path; do
    case "$path" in
    *.ko) cp "$path" "$root/lib/modules/" ;;
    *.ko.xz) xz -dc "$path" >"$root/lib/modules/$(basename "${path%.xz}")" ;;
    *) die "unexpected module file $path" ;;
    esac
    basename "${path%.xz}" >>"$root/lib/modules/load-order"
done <"$root/order.tmp"
rm "$root/order.tmp"

# Uncompressed: the kernel unpacks it faster than it would inflate it.
(cd "$root" && find . -print0 | cpio --null -o -H newc --quiet) >"$output.part"
mv "$output.part" "$output"
