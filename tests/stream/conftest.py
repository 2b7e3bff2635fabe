# SPDX-License-Identifier: LGPL-2.1-or-later
"""Process-level fixtures: a stream-harness process serving a real socket."""
import json
import os
import socket
import subprocess

import pytest


class Harness:
    """A running stream-harness; commands go to its stdin, one reply line each."""

    def __init__(self, tmp_path, *args, activate=False):
        self.path = str(tmp_path / "run" / "readings.sock")
        exe = os.environ["STREAM_HARNESS"]
        if activate:
            # The real tool systemd tests socket activation with.
            os.makedirs(os.path.dirname(self.path), exist_ok=True)
            cmd = ["systemd-socket-activate", "-l", self.path, exe, *args]
        else:
            cmd = [exe, "--socket", self.path, *args]
        self.log_path = tmp_path / f"harness-{len(os.listdir(tmp_path))}.log"
        with open(self.log_path, "wb") as log:
            self.proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                         stderr=log, text=True, bufsize=1)
        self.activate = activate
        if not activate:
            self.ready = self.proc.stdout.readline().strip()
            assert self.ready.startswith("ready "), self.ready

    @property
    def pid(self):
        return self.proc.pid

    def command(self, line):
        self.proc.stdin.write(line + "\n")
        self.proc.stdin.flush()
        return self.proc.stdout.readline().strip()

    def stats(self):
        return json.loads(self.command("stats"))

    def fd_count(self):
        return len(os.listdir(f"/proc/{self.pid}/fd"))

    def rss_kib(self):
        with open(f"/proc/{self.pid}/status") as status:
            for line in status:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
        raise AssertionError("no VmRSS")

    def sanitized(self):
        """Built with ASan: its quarantine keeps freed memory, so RSS grows
        by design and LeakSanitizer (at exit) checks for leaks instead."""
        with open(f"/proc/{self.pid}/maps") as maps:
            return "libasan" in maps.read()

    def log(self):
        return self.log_path.read_text(errors="replace")

    def close(self):
        if self.proc.poll() is None:
            self.proc.stdin.close()
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        assert self.proc.returncode == 0, f"harness exited with {self.proc.returncode}"


@pytest.fixture
def harness_factory(tmp_path):
    started = []

    def start(*args, activate=False):
        harness = Harness(tmp_path, *args, activate=activate)
        started.append(harness)
        return harness

    yield start
    for harness in started:
        harness.close()


class Client:
    """A real client socket with a line buffer."""

    def __init__(self, path, timeout=20):
        self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self.sock.settimeout(timeout)
        self.sock.connect(path)
        self.buffer = b""

    def line(self):
        while b"\n" not in self.buffer:
            chunk = self.sock.recv(65536)
            if not chunk:
                raise EOFError(self.buffer)
            self.buffer += chunk
        line, _, self.buffer = self.buffer.partition(b"\n")
        return line

    def json(self):
        return json.loads(self.line())

    def until(self, cls):
        """Messages up to and including the first of class `cls`."""
        seen = []
        while True:
            message = self.json()
            seen.append(message)
            if message["class"] == cls:
                return seen

    def send(self, text):
        self.sock.sendall(text.encode() if isinstance(text, str) else text)

    def log(self):
        return self.log_path.read_text(errors="replace")

    def close(self):
        self.sock.close()


@pytest.fixture
def connect():
    clients = []

    def make(path, **kwargs):
        client = Client(path, **kwargs)
        clients.append(client)
        return client

    yield make
    for client in clients:
        client.close()
