#!/usr/bin/env python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""Summarise meson testlog.json files; fail when any test failed, skipped or none ran."""
import json
import sys


def main(paths):
    results = {}
    for path in paths:
        try:
            log = open(path, encoding="utf-8")
        except FileNotFoundError:
            print(f"MISSING test log (that run never happened): {path}")
            results[path] = "MISSING"
            continue
        with log:
            for line in log:
                line = line.strip()
                if line:
                    entry = json.loads(line)
                    results[f"{path}: {entry['name']}"] = entry["result"]
    passed = sum(1 for r in results.values() if r in ("OK", "EXPECTEDFAIL"))
    skipped = [n for n, r in results.items() if r == "SKIP"]
    failed = [n for n, r in results.items() if r not in ("OK", "EXPECTEDFAIL", "SKIP")]
    for name in skipped:
        print(f"SKIPPED (counts as a failure here): {name}")
    for name in failed:
        print(f"FAILED: {name}")
    print(f"{passed} passed, {len(failed) + len(skipped)} failed, 0 skipped")
    return 0 if results and not failed and not skipped else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
