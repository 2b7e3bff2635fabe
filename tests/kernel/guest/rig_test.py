# SPDX-License-Identifier: LGPL-2.1-or-later
"""unittest glue for the guest tests: pytest takes ten seconds just to import
under software emulation, unittest a fraction of one.

usage (in the guest): python3 rig_test.py MODULE...   e.g. test_driver
"""
import os
import sys
import time
import unittest
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from chip import Chip, find_device  # noqa: E402

_chip = None


def in_guest() -> bool:
    # Refuse to load modules into a host's kernel by mistake.  An
    # autopkgtest testbed that may be broken (isolation-machine,
    # debian/tests/system) says so.
    return ("accelcal.job=" in Path("/proc/cmdline").read_text()
            or os.environ.get("ACCELCAL_TESTBED") == "isolation-machine")


def chip() -> Chip:
    """The real driver bound to the emulated chip, loaded once per run."""
    global _chip
    if _chip is None:
        _chip = Chip(os.environ["ACCELCAL_CHIP_MODULE"])
        _chip.load()
    return _chip


def device() -> Path:
    """The driver's IIO device directory, rebound if a test unbound it."""
    return find_device() or chip().bind_driver()


class TimedResult(unittest.TextTestResult):
    """Says how long each test took: the rig's budget is tight."""

    def startTest(self, test):
        self._started = time.monotonic()
        super().startTest(test)

    def stopTest(self, test):
        super().stopTest(test)
        self.stream.writeln(f"    ({time.monotonic() - self._started:.1f} s)")
        self.stream.flush()


def main() -> int:
    if not in_guest():
        print("rig_test: these tests run inside the kernel rig (tests/kernel/run-rig.sh)", file=sys.stderr)
        return 2
    print(f"rig_test: started after {Path('/proc/uptime').read_text().split()[0]} s", flush=True)
    suite = unittest.defaultTestLoader.loadTestsFromNames(sys.argv[1:])
    result = unittest.TextTestRunner(stream=sys.stdout, verbosity=2, resultclass=TimedResult).run(suite)
    if _chip is not None:
        _chip.unload()
    return 0 if result.wasSuccessful() else 1


if __name__ == "__main__":
    sys.exit(main())
