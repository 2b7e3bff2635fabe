# SPDX-License-Identifier: LGPL-2.1-or-later
"""Pointed at a peer that is not accelcald (a wrong socket path, another
service), the C library and the Python module refuse it in one line instead
of taking its bytes for readings or waiting for ever: the first message must
be HELLO, within ACCELCAL_WIRE_HELLO_TIMEOUT_MS, of the major version they
speak."""
import os
import socket
import subprocess
import sys
import tempfile
import threading
import time

import pytest

import accelcal

EXAMPLES = os.path.join(os.path.dirname(__file__), "..", "..", "docs", "examples")
ACCEL = b'{"class":"ACCEL","seq":1,"t_ns":1,"x":0.1,"y":0.2,"z":9.8}\n'

# What each impostor sends once a client connects (None: nothing, ever).
PEERS = {
    "silent": None,
    "readings-without-hello": ACCEL * 50,
    "another-protocol": b"SSH-2.0-OpenSSH_9.2p1 Debian-2+deb12u3\r\n",
    "binary-noise": bytes(range(256)) * 80,
    "json-not-hello": b'{"jsonrpc":"2.0","method":"ready"}\n' + ACCEL * 5,
}


class Impostor:
    """A Unix socket server that answers every connection with `greeting`."""

    def __init__(self, greeting):
        self.greeting = greeting
        self.dir = tempfile.TemporaryDirectory()
        self.path = os.path.join(self.dir.name, "not-accelcald.sock")
        self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self.sock.bind(self.path)
        self.sock.listen(16)
        self.connections = []
        self.thread = threading.Thread(target=self._serve, daemon=True)
        self.thread.start()

    def _serve(self):
        while True:
            try:
                conn, _ = self.sock.accept()
            except OSError:
                return
            self.connections.append(conn)
            if self.greeting:
                try:
                    conn.sendall(self.greeting)
                except OSError:
                    pass

    def close(self):
        self.sock.close()
        for conn in self.connections:
            conn.close()
        self.dir.cleanup()


@pytest.fixture(params=sorted(PEERS))
def impostor(request):
    peer = Impostor(PEERS[request.param])
    yield peer
    peer.close()


def run(cmd, path):
    start = time.monotonic()
    result = subprocess.run(cmd, capture_output=True, text=True, timeout=60,
                            env=dict(os.environ, ACCELCAL_SOCKET=path))
    return result, time.monotonic() - start


def check_refused(result, elapsed, program):
    assert result.returncode != 0, result
    assert result.stdout.strip() == "", "readings were taken from a peer that is not accelcald"
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr  # one line, no traceback
    assert lines[0].startswith(program + ": ") and "not accelcald" in lines[0], lines
    # Refused within the greeting's bound, not after a caller's timeout.
    assert elapsed < 5 + 10, elapsed


@pytest.mark.parametrize("program", ["ACCEL_CLIENT_C", "ACCEL_POLL_C"])
def test_c_examples_refuse(impostor, program):
    path = os.environ[program]
    result, elapsed = run([path, "5"], impostor.path)
    check_refused(result, elapsed, os.path.basename(path).replace("-example", "").replace("-", "_"))


@pytest.mark.parametrize("example", ["accel_client.py", "accel_async.py"])
def test_python_examples_refuse(impostor, example):
    result, elapsed = run([sys.executable, os.path.join(EXAMPLES, example), "5"], impostor.path)
    check_refused(result, elapsed, example)


def test_module_raises_not_accelcald(impostor):
    with pytest.raises(accelcal.NotAccelcaldError) as raised:
        with accelcal.Client(impostor.path) as client:
            client.read()
    assert impostor.path in str(raised.value)
    assert isinstance(raised.value, accelcal.ProtocolError)


def test_a_daemon_of_another_major_version_is_refused():
    peer = Impostor(b'{"class":"HELLO","proto":2,"proto_minor":0}\n' + ACCEL * 5)
    try:
        result, _ = run([os.environ["ACCEL_CLIENT_C"], "5"], peer.path)
        assert result.returncode != 0 and result.stdout == ""
        assert "protocol version" in result.stderr, result.stderr
        with pytest.raises(accelcal.ProtocolError):
            with accelcal.Client(peer.path) as client:
                client.read()
    finally:
        peer.close()
