#!/usr/bin/env python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""Summarise meson testlog.json files; fail when any test failed, skipped or none ran.

With --failures FILE, the last lines of each failed test's output go to FILE,
for the caller to print last: CI keeps only the tail of a run's output, and a
failure's reason belongs in it.
"""
import argparse
import json
import sys

TAIL_LINES = 30


# What names a failure in GoogleTest's, pytest's and meson's output.
FAILURE_MARKS = ("Failure", "FAILED", "Error", "error:", "assert")


def tail(text, lines=TAIL_LINES):
    """The lines that name failures (a test's output often ends in a list of
    names, its reasons further up), then the last lines."""
    all_lines = text.rstrip("\n").split("\n")
    marked = [line for line in all_lines[:-lines] if any(m in line for m in FAILURE_MARKS)]
    return "\n".join(marked[:lines] + ["[...]"] * bool(marked) + all_lines[-lines:])


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--failures", help="write the tail of each failed test's output here")
    parser.add_argument("logs", nargs="+")
    args = parser.parse_args(argv)
    paths = args.logs
    results = {}
    outputs = {}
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
                    name = f"{path}: {entry['name']}"
                    results[name] = entry["result"]
                    outputs[name] = entry.get("stdout") or ""
    passed = sum(1 for r in results.values() if r in ("OK", "EXPECTEDFAIL"))
    skipped = [n for n, r in results.items() if r == "SKIP"]
    failed = [n for n, r in results.items() if r not in ("OK", "EXPECTEDFAIL", "SKIP")]
    for name in skipped:
        print(f"SKIPPED (counts as a failure here): {name}")
    for name in failed:
        print(f"FAILED: {name}")
    print(f"{passed} passed, {len(failed) + len(skipped)} failed, 0 skipped")
    if args.failures:
        with open(args.failures, "w", encoding="utf-8") as out:
            for name in failed:
                out.write(f"--- the end of {name}'s output:\n{tail(outputs.get(name, ''))}\n")
    return 0 if results and not failed and not skipped else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
