#!/usr/bin/env python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""Print the ninja targets (output files, relative to the build directory)
that the tests of the given meson suites need: their programs and everything
they declare with `depends:`.  CI builds only these in its extra
configurations (cross, sanitized), so that it compiles what it then runs.

    scripts/suite-targets.py BUILD-DIR SUITE...
"""
import json
import os
import subprocess
import sys


def introspect(build, what):
    out = subprocess.run(["meson", "introspect", what, build], check=True,
                         capture_output=True, text=True).stdout
    return json.loads(out)


def main(build, suites):
    build = os.path.abspath(build)
    files = {t["id"]: t["filename"] for t in introspect(build, "--targets")}
    wanted = set()
    for test in introspect(build, "--tests"):
        # Suites are reported as "project:suite".
        if not set(suites) & {s.split(":")[-1] for s in test["suite"]}:
            continue
        outputs = [f for dep in test["depends"] for f in files.get(dep, [])]
        outputs.append(test["cmd"][0])
        wanted.update(os.path.relpath(f, build) for f in outputs
                      if f.startswith(build + os.sep))
    if not wanted:
        sys.exit(f"suite-targets: no test programs of {', '.join(suites)} in {build}")
    print("\n".join(sorted(wanted)))


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2:])
