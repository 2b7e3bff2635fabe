#!/usr/bin/python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""play_person.py [--seed N] [--fidget POSE] [--stdout FILE] -- CMD ARGS...

Runs CMD (calib-wizard run ...), passes its output through, and plays the
person holding the emulated board: whenever the output asks for a pose, the
board is turned into it (see person.py).  With --fidget POSE, the person
moves the board while that pose is first being captured, so the wizard
rejects it and asks again.  Exits with CMD's status.

Needs $ACCELCAL_EMU_CONTROL: run it under tests/emulator/emulated-mpu6050.
"""

import argparse
import os
import subprocess
import sys
import threading

sys.dont_write_bytecode = True
sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))

from person import POSE_RE, REJECTED_RE, TARGET_RE, Person  # noqa: E402


def main(argv):
    split = argv.index("--") if "--" in argv else len(argv)
    parser = argparse.ArgumentParser(usage=__doc__.strip().splitlines()[0])
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--fidget", type=int, default=0)
    parser.add_argument("--stdout", help="send CMD's stdout to this file and follow its stderr "
                        "(as `calib-wizard run --json > FILE` in a shell)")
    opts = parser.parse_args(argv[:split])
    cmd = argv[split + 1:]
    if not cmd:
        parser.error("no command given after --")

    person = Person(seed=opts.seed)
    # The person reads the whole terminal: stdout and stderr.
    if opts.stdout:
        with open(opts.stdout, "w") as data:
            child = subprocess.Popen(cmd, stdout=data, stderr=subprocess.PIPE, text=True,
                                     bufsize=1)
        seen = child.stderr
    else:
        child = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                 bufsize=1)
        seen = child.stdout
    pose = None
    fidgeted = False
    actions = []
    for line in seen:
        sys.stdout.write(line)
        sys.stdout.flush()
        m = POSE_RE.search(line)
        if m:
            pose = int(m.group(1))
            continue
        t = TARGET_RE.search(line)
        if t and pose is not None:
            direction = tuple(float(v) for v in t.groups())
            # Act beside the reading, so that the output keeps flowing.
            worker = threading.Thread(target=person.hold, args=(direction, line.split(";")[0]
                                                                .replace("Target:", "").strip()))
            worker.start()
            actions.append(worker)
            continue
        if opts.fidget and pose == opts.fidget and not fidgeted and "Capturing pose" in line:
            fidgeted = True
            person.fidget()
        elif REJECTED_RE.search(line):
            person.calm()
    for worker in actions:
        worker.join()
    return child.wait()


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
