# SPDX-License-Identifier: LGPL-2.1-or-later
"""The package build's tests are self-contained (issue 15).

dpkg-buildpackage runs debian/rules' selection of the unit suite; a source
package has nothing outside its tree, so no test in that selection may read
../shared (the recorded real data).  Those tests are suite real-data, which
CI runs by that name; debian/rules also leaves it out explicitly, so that a
test put in both suites cannot slip into the package build.

Checked on this build tree: the selection is taken from debian/rules itself,
and none of its tests names ../shared.  The sanitized lane runs the unit and
integration suites with ../shared hidden (scripts/sanitize.sh)."""

import json
import re
import shlex


from packaging_support import BUILD_ROOT, SOURCE_ROOT, run

SHARED = (SOURCE_ROOT / ".." / "shared").resolve()


def rules_selection():
    """The suite options of the `meson test` that debian/rules runs."""
    rules = (SOURCE_ROOT / "debian" / "rules").read_text().replace("\\\n", " ")
    commands = [line for line in rules.splitlines() if re.match(r"\s*meson test\b", line)]
    assert len(commands) == 1, commands
    words = shlex.split(commands[0])
    selection = []
    for i, word in enumerate(words):
        if word in ("--suite", "--no-suite"):
            selection += [word, words[i + 1]]
    return selection


def listed(*selection):
    out = run(["meson", "test", "-C", str(BUILD_ROOT), "--no-rebuild", "--list", *selection])
    return {line.strip() for line in out.stdout.splitlines() if line.strip()}


def names(tests):
    return {t.split(" / ", 1)[-1] for t in tests}


def test_the_package_build_leaves_out_the_real_data_suite():
    selection = rules_selection()
    assert selection[:2] == ["--suite", "unit"], selection
    assert ["--no-suite", "real-data"] == selection[2:4], selection
    real = listed("--suite", "real-data")
    assert any("capture-real-data" in name for name in real), real
    assert not (names(listed(*selection)) & names(real))


def introspect(what):
    return json.loads(run(["meson", "introspect", str(BUILD_ROOT), what]).stdout)


def outside_the_tree(tests):
    """The tests among these that name ../shared: in their command,
    arguments, environment or working directory, or their program in its
    compile flags (the real-data programs get the recordings' path as
    -DACCELCAL_REAL_DATA).  The spellings: meson's (source/../shared) and the
    resolved path."""
    spellings = (str(SOURCE_ROOT / ".." / "shared"), str(SHARED))
    flags = {}
    for target in introspect("--targets"):
        parameters = [p for source in target["target_sources"] for p in source.get("parameters", [])]
        for filename in target["filename"]:
            flags[filename] = parameters
    found = set()
    for test in tests:
        words = list(test["cmd"]) + list((test.get("env") or {}).values())
        words += [test.get("workdir") or ""] + flags.get(test["cmd"][0], [])
        if any(spelling in word for word in words for spelling in spellings):
            found.add(test["name"])
    return found


def test_the_package_build_selection_names_nothing_outside_the_tree():
    """What a source package's build runs reaches nothing outside its tree.
    That the unit and integration suites also pass with ../shared hidden is
    run by the sanitized lane (scripts/sanitize.sh mounts an empty directory
    over it), where those suites are built."""
    selected = names(listed(*rules_selection()))
    tests = [t for t in introspect("--tests") if t["name"] in selected]
    assert tests, "the selection is empty"
    assert not outside_the_tree(tests)
    # The check sees what it is for: every real-data test names ../shared.
    real = [t for t in introspect("--tests") if "accelcal:real-data" in t["suite"]]
    assert {t["name"] for t in real} == outside_the_tree(real)
