#!/bin/bash
# SPDX-License-Identifier: LGPL-2.1-or-later
#
# Print the version of the installed Debian kernel that the rig boots: the
# newest one with an image in /boot, headers to build modules against and the
# inv_mpu6050 driver.  Not `uname -r`: the host may run another kernel.
set -euo pipefail

for image in $(ls /boot/vmlinuz-* 2>/dev/null | sort -rV); do
    version=${image#/boot/vmlinuz-}
    if [ -f "/lib/modules/$version/build/Makefile" ] &&
        modprobe -S "$version" --show-depends inv-mpu6050-i2c >/dev/null 2>&1; then
        echo "$version"
        exit 0
    fi
done
echo "kernel-version: no kernel in /boot with headers and inv-mpu6050-i2c" \
    "(install linux-image-amd64 linux-headers-amd64)" >&2
exit 1
