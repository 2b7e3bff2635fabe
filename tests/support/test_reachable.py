# SPDX-License-Identifier: LGPL-2.1-or-later
"""reachable(): a program in a folder no other user may enter (a clone under
/root, or in a `mktemp -d` folder) still runs as 'nobody' through the copy it
returns, and a file others can already reach is not copied."""
import contextlib
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from reachable import reachable  # noqa: E402

NOBODY = 65534


def as_nobody(*cmd):
    return subprocess.run(["setpriv", "--reuid=%d" % NOBODY, "--regid=%d" % NOBODY,
                           "--clear-groups", *cmd], capture_output=True, text=True, timeout=30)


@contextlib.contextmanager
def private_file(name, text, mode):
    """A file in a folder only its owner (root) may enter."""
    with tempfile.TemporaryDirectory() as private:
        os.chmod(private, 0o700)
        path = os.path.join(private, name)
        with open(path, "w") as f:
            f.write(text)
        os.chmod(path, mode)
        yield path


def test_a_script_in_a_private_folder_runs_as_nobody_through_its_copy():
    with private_file("probe.py", "import os; print(os.getuid())\n", 0o644) as script:
        # The folder is what stops it, as a clone under /root would.
        assert "Permission denied" in as_nobody(sys.executable, script).stderr
        copy = reachable(script)
        assert copy != script and not copy.startswith(os.path.dirname(script))
        out = as_nobody(sys.executable, copy)
        assert out.returncode == 0 and out.stdout.strip() == str(NOBODY), out
        assert reachable(script) == copy  # one copy per file


def test_an_executable_keeps_its_execute_bit():
    with private_file("hello", "#!/bin/sh\necho hello from $(id -u)\n", 0o755) as program:
        out = as_nobody(reachable(program))
        assert out.returncode == 0 and out.stdout.strip() == "hello from %d" % NOBODY, out


def test_a_file_others_can_reach_is_used_in_place():
    assert reachable("/bin/sh") == "/bin/sh"
