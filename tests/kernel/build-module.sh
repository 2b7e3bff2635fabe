#!/bin/bash
# SPDX-License-Identifier: LGPL-2.1-or-later
#
# Build the emulated MPU6050 chip module out of tree against the headers of
# KERNEL_VERSION.  Kbuild writes next to its sources, so it builds a copy.
#
# usage: build-module.sh KERNEL_VERSION SOURCE_DIR OUTPUT_KO
set -euo pipefail

version=$1
source=$(realpath "$2")
output=$(realpath "$3")
scratch=$output.build

rm -rf "$scratch"
mkdir -p "$scratch"
cp "$source"/Kbuild "$source"/*.c "$scratch/"
# Without the kernel's vmlinux kbuild cannot add BTF, and says so: not ours.
make -s -C "/lib/modules/$version/build" M="$scratch" W=1 modules 2>&1 |
    { grep -v '^Skipping BTF generation' || true; } >&2
[ "${PIPESTATUS[0]}" = 0 ]
cp "$scratch/mpu6050_chip.ko" "$output"
rm -rf "$scratch"
