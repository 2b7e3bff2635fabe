# SPDX-License-Identifier: LGPL-2.1-or-later
"""What the calling user may open of an IIO device: run as that user (setpriv)
by the permission tests of the emulated tree (tests/reliability) and of the
kernel rig (tests/kernel/guest).

usage: python3 open_probe.py DEVICE_DIR NODE

Prints JSON: "writable", the device's files (relative, symbolic links not
followed) that open(O_WRONLY) succeeds on — nothing is written — and
"node", the outcome of opening NODE read-only ("r") and read-write ("rw"):
"ok" or the error's text."""
import json
import os
import sys


def main():
    device, node = sys.argv[1], sys.argv[2]
    writable = []
    for top, _dirs, files in os.walk(device):
        for name in files:
            path = os.path.join(top, name)
            if os.path.islink(path):
                continue
            try:
                os.close(os.open(path, os.O_WRONLY | os.O_NONBLOCK))
                writable.append(os.path.relpath(path, device))
            except OSError:
                pass
    opened = {}
    for mode, flag in (("r", os.O_RDONLY), ("rw", os.O_RDWR)):
        try:
            os.close(os.open(node, flag | os.O_NONBLOCK))
            opened[mode] = "ok"
        except OSError as e:
            opened[mode] = e.strerror
    print(json.dumps({"writable": sorted(writable), "node": opened}))


if __name__ == "__main__":
    main()
