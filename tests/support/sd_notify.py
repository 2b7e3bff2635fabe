# SPDX-License-Identifier: LGPL-2.1-or-later
"""The receiving end of sd_notify() for the tests that start accelcald: what
systemd would see of its READY=1, STATUS= and WATCHDOG=1."""
import os
import socket
import threading


class NotifySocket:
    """The receiving end of sd_notify(): what systemd would see.

    Read continuously in a thread, as systemd reads it: a datagram socket's
    queue holds only a few messages (net.unix.max_dgram_qlen), and
    sd_notify() blocks the daemon's event loop on a full one, so a test with
    many state changes (unplug cycles, Saves) must never leave it unread."""

    def __init__(self, directory):
        self.path = os.path.join(directory, "notify.sock")
        self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
        self.sock.bind(self.path)
        self.sock.settimeout(0.1)
        self.messages = []
        self._lock = threading.Lock()
        self._closing = threading.Event()
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self):
        while not self._closing.is_set():
            try:
                data = self.sock.recv(4096)
            except socket.timeout:
                continue
            except OSError:
                return
            message = dict(line.split("=", 1) for line in data.decode().splitlines() if "=" in line)
            with self._lock:
                self.messages.append(message)

    def poll(self):
        """Every message received so far (a copy)."""
        with self._lock:
            return list(self.messages)

    def has(self, key, value=None):
        return any(key in m and (value is None or m[key] == value) for m in self.poll())

    def close(self):
        self._closing.set()
        self._reader.join(timeout=5)
        self.sock.close()
