# SPDX-License-Identifier: LGPL-2.1-or-later
"""The build tree's accelcal-uninstalled.pc is enough to build a client:
pkg-config --cflags finds <accelcal/client.h>, --libs links libaccelcal.so,
and the program runs against it (issue 26)."""
import json
import os
import pathlib
import subprocess

BUILD = pathlib.Path(os.environ["ACCELCAL_BUILD_ROOT"])
UNINSTALLED = BUILD / "meson-uninstalled"

PROGRAM = r"""
#include <accelcal/client.h>
#include <stdio.h>

int main(void) {
    accelcal_client *client = accelcal_client_new(NULL);
    if (!client)
        return 1;
    printf("%s\n", accelcal_client_is_connected(client) ? "connected" : "not connected");
    accelcal_client_free(client);
    return 0;
}
"""


def pkg_config(*args):
    env = dict(os.environ, PKG_CONFIG_PATH=str(UNINSTALLED))
    env.pop("PKG_CONFIG_LIBDIR", None)
    out = subprocess.run(["pkg-config", *args, "accelcal-uninstalled"], env=env,
                         check=True, capture_output=True, text=True)
    return out.stdout.split()


def sanitizer_flags():
    """A client of a sanitized build's library is built sanitized too: the
    sanitizers' runtime must come first in the program, not in a library
    (scripts/sanitize.sh builds this tree with b_sanitize)."""
    options = json.loads((BUILD / "meson-info" / "intro-buildoptions.json").read_text())
    value = next((o["value"] for o in options if o["name"] == "b_sanitize"), "none")
    return [] if value in ("none", "") else [f"-fsanitize={value}"]


def test_the_pc_file_names_no_placeholder_url():
    text = (UNINSTALLED / "accelcal-uninstalled.pc").read_text()
    assert "example.org" not in text


def test_a_client_builds_and_runs_through_the_uninstalled_pc(tmp_path):
    source = tmp_path / "client.c"
    source.write_text(PROGRAM)
    binary = tmp_path / "client"
    subprocess.run(["cc", "-std=c11", "-Werror", *sanitizer_flags(), str(source), "-o",
                    str(binary), *pkg_config("--cflags"), *pkg_config("--libs")],
                   check=True, capture_output=True, text=True)
    libdirs = [flag[2:] for flag in pkg_config("--libs-only-L")]
    env = dict(os.environ, LD_LIBRARY_PATH=":".join(libdirs))
    run = subprocess.run([str(binary)], env=env, check=True, capture_output=True, text=True)
    assert run.stdout == "not connected\n"
