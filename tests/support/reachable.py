# SPDX-License-Identifier: LGPL-2.1-or-later
"""Files an unprivileged test process must run, where it can reach them.

The tests run programs and scripts as other users (setpriv: 'nobody', the
daemon's own user).  A clone of the repository may sit where no other user
can enter: /root is mode 0700 on Debian, and so is a `mktemp -d` folder.
`reachable(path)` returns `path` itself when every directory above it lets
others through and the file lets them read (and run) it, else a copy in a
private-to-this-run directory that everyone may enter, made once per file.
The copies go when the test process ends.
"""
import atexit
import os
import shutil
import stat
import tempfile

_copies = {}
_directory = None


def _others_can_use(path):
    """Whether a user who is neither owner nor in the group can read (and,
    for an executable, run) `path` through its directories."""
    st = os.stat(path)
    wanted = stat.S_IROTH | (stat.S_IXOTH if st.st_mode & stat.S_IXUSR else 0)
    if st.st_mode & wanted != wanted:
        return False
    directory = os.path.dirname(os.path.abspath(path))
    while True:
        if not os.stat(directory).st_mode & stat.S_IXOTH:
            return False
        parent = os.path.dirname(directory)
        if parent == directory:
            return True
        directory = parent


def _copy_directory():
    global _directory
    if _directory is None:
        # Not under a private $TMPDIR: /tmp itself is 1777.
        _directory = tempfile.mkdtemp(prefix="accelcal-reachable.", dir="/tmp")
        os.chmod(_directory, 0o755)
        atexit.register(shutil.rmtree, _directory, True)
    return _directory


def reachable(path):
    """`path`, or a copy of it that any user can read and run."""
    path = os.path.abspath(path)
    if _others_can_use(path):
        return path
    if path not in _copies:
        # One folder per source, so that two files of one name do not meet.
        folder = tempfile.mkdtemp(dir=_copy_directory())
        os.chmod(folder, 0o755)
        copy = os.path.join(folder, os.path.basename(path))
        shutil.copy2(path, copy)
        os.chmod(copy, 0o755 if os.stat(path).st_mode & stat.S_IXUSR else 0o644)
        _copies[path] = copy
    return _copies[path]
