# SPDX-License-Identifier: LGPL-2.1-or-later
"""A raw client of accelcald's readings socket for tests that judge the
daemon's own lines (the client libraries are tested on their own): it
connects, keeps the HELLO line, sends commands and reads messages of a
class."""
import json
import socket

# Upper bound on any wait: only there so that a hang fails.
PATIENCE = 60.0


class Readings:
    """A client of the readings socket: HELLO in `hello`, then messages."""

    def __init__(self, path, timeout=PATIENCE):
        self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self.sock.settimeout(timeout)
        self.sock.connect(path)
        self.file = self.sock.makefile("rb")
        self.hello = json.loads(self.file.readline())

    def send(self, command):
        self.sock.sendall((json.dumps(command) + "\n").encode())

    def line_of(self, cls):
        """The next message of class `cls`."""
        while True:
            message = json.loads(self.file.readline())
            if message.get("class") == cls:
                return message

    def accel(self, count):
        return [self.line_of("ACCEL") for _ in range(count)]

    def mean(self, count):
        samples = self.accel(count)
        return [sum(s[k] for s in samples) / len(samples) for k in ("x", "y", "z")]

    def close(self):
        self.file.close()
        self.sock.close()
