#!/usr/bin/env python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""Extract the ELF vmlinux from a Debian (XZ-compressed) bzImage.

QEMU boots an ELF vmlinux through its PVH entry point, skipping the real-mode
setup and the decompressor: under software emulation that halves the boot.

usage: extract-vmlinux.py BZIMAGE OUTPUT
"""
import lzma
import os
import sys

XZ_MAGIC = b"\xfd7zXZ\x00"
ELF_MAGIC = b"\x7fELF"


def extract(image: bytes) -> bytes:
    start = image.find(XZ_MAGIC)
    while start >= 0:
        decompressor = lzma.LZMADecompressor(format=lzma.FORMAT_XZ)
        try:
            # The payload is followed by the bzImage trailer: stop at the
            # end of the XZ stream and ignore what follows.
            data = decompressor.decompress(image[start:])
        except lzma.LZMAError:
            data = b""
        if data.startswith(ELF_MAGIC):
            return data
        start = image.find(XZ_MAGIC, start + 1)
    raise ValueError("no XZ-compressed ELF payload found")


def main() -> int:
    if len(sys.argv) != 3:
        print(__doc__.strip().splitlines()[-1], file=sys.stderr)
        return 2
    source, target = sys.argv[1], sys.argv[2]
    try:
        with open(source, "rb") as f:
            vmlinux = extract(f.read())
    except (OSError, ValueError) as e:
        print(f"extract-vmlinux: Failed to extract {source}: {e}", file=sys.stderr)
        return 1
    partial = target + ".part"
    with open(partial, "wb") as f:
        f.write(vmlinux)
    os.replace(partial, target)
    return 0


if __name__ == "__main__":
    sys.exit(main())
