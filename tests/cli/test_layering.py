# SPDX-License-Identifier: LGPL-2.1-or-later
"""calib-wizard's folders are layers (HACKING.md, "The map"), lowest first:
clients/ (the daemon's D-Bus and socket ends), views/ (what it draws),
commands/ (the subcommands).  Each is a static library that links only the
ones below it (tools/calib_wizard/meson.build); this test holds the includes
to the same order, since every folder is on every library's include path:
a header of a higher folder included from a lower one fails here."""

import re
from pathlib import Path

import pytest

TOOL = Path(__file__).resolve().parents[2] / "tools" / "calib_wizard"
# Lowest first, as tools/calib_wizard/meson.build enters them.
LAYERS = ["clients", "views", "commands"]
INCLUDE = re.compile(r'^\s*#\s*include\s*"([^"/]+)/[^"]*"', re.MULTILINE)


def upward_includes(folder, text):
    """The includes in `text`, a file of `folder`, of a folder above it."""
    rank = LAYERS.index(folder)
    return [m.group(0).strip() for m in INCLUDE.finditer(text)
            if m.group(1) in LAYERS and LAYERS.index(m.group(1)) > rank]


def sources():
    for folder in LAYERS:
        for path in sorted((TOOL / folder).iterdir()):
            if path.suffix in (".h", ".cpp"):
                yield folder, path


def test_the_layers_are_the_folders_meson_enters():
    entered = re.findall(r"^subdir\('([^']+)'\)", (TOOL / "meson.build").read_text(),
                         re.MULTILINE)
    assert entered == LAYERS
    assert {p.name for p in TOOL.iterdir() if p.is_dir()} == set(LAYERS)


def test_no_folder_includes_a_folder_above_it():
    found = [f"{path.relative_to(TOOL)}: {line}" for folder, path in sources()
             for line in upward_includes(folder, path.read_text())]
    assert len(list(sources())) > 30
    assert found == [], "a lower folder includes a higher one:\n" + "\n".join(found)


@pytest.mark.parametrize("folder, text, expected", [
    ("clients", '#include "views/output.h"\n', ['#include "views/output.h"']),
    ("clients", '#  include "commands/options.h"\n', ['#  include "commands/options.h"']),
    ("views", '#include "clients/exit_code.h"\n#include "commands/cmd_check.h"\n',
     ['#include "commands/cmd_check.h"']),
    ("views", '#include "views/terminal.h"\n#include "fit/thermal.h"\n', []),
    ("commands", '#include "views/output.h"\n#include "clients/bus_client.h"\n', []),
])
def test_an_upward_include_is_found(folder, text, expected):
    assert upward_includes(folder, text) == expected
