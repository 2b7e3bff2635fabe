# SPDX-License-Identifier: LGPL-2.1-or-later
"""The readings socket at process level: a stream-harness process (StreamServer
on sd-event with synthetic readings) and real clients (the example clients of
docs/examples are tests/client's)."""
import os
import socket
import stat
import struct
import threading
import time

from stream_clients import connect_many, read_in_order


def expected_x(seq):
    return (seq % 1000) / 1000


def test_sixty_four_clients_at_1khz_get_every_sample_in_order(harness_factory):
    harness = harness_factory("--rate", "1000", "--count", "3000")
    socks = connect_many(harness.path, 64)
    while harness.stats()["clients"] < 64:
        time.sleep(0.01)
    assert harness.command("start") == "ok"
    read_in_order(socks, 3000, first_seq=1)
    stats = harness.stats()
    assert stats["dropped"] == 0 and stats["clients"] == 64
    for sock in socks:
        sock.close()


def test_a_client_that_never_reads_is_cut_off_and_others_are_not_delayed(
        harness_factory, connect):
    harness = harness_factory("--rate", "1000", "--batch", "20", "--queue-limit", "16384",
                              "--stall-timeout-ms", "300")
    reader = connect(harness.path)
    silent = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    silent.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    silent.connect(harness.path)
    assert reader.json()["class"] == "HELLO"
    assert harness.command("start") == "ok"
    expected = 1
    while harness.stats()["cut_off"] == 0 or expected < 5000:
        message = reader.json()
        assert message["class"] == "ACCEL", message
        assert message["seq"] == expected
        expected += 1
    assert harness.command("stop") == "ok"
    stats = harness.stats()
    assert stats["clients"] == 1 and stats["cut_off"] == 1 and stats["dropped"] > 0
    # What the silent client finally reads: what fitted, then EOF.
    silent.settimeout(10)
    data = b""
    while chunk := silent.recv(65536):
        data += chunk
    assert data.startswith(b'{"class":"HELLO"')
    silent.close()


def test_garbage_half_lines_and_megabyte_lines_get_errors_and_the_server_stays_healthy(
        harness_factory, connect):
    harness = harness_factory()
    healthy = connect(harness.path)
    noisy = connect(harness.path)
    healthy.json()
    noisy.json()

    # A client that leaves in the middle of a line.
    half = connect(harness.path)
    half.send('{"cmd":"wat')
    half.close()

    noisy.send(b"\x00\xff garbage\n[]\n{\"cmd\":\"selfdestruct\"}\n")
    # Sent from a thread: the server reads while we write, as it must.
    big = b'{"cmd":"ping","pad":"' + b"x" * (1 << 20) + b'"}\n{"cmd":"ping","id":1}\n'
    sender = threading.Thread(target=noisy.send, args=(big,))
    sender.start()
    messages = noisy.until("PONG")
    sender.join()
    codes = [m["code"] for m in messages if m["class"] == "ERROR"]
    assert codes == ["bad-json", "bad-json", "unknown-command", "line-too-long"]
    assert messages[-1] == {"class": "PONG", "id": 1}

    assert harness.command("publish 5") == "ok"
    assert [healthy.json()["seq"] for _ in range(5)] == [1, 2, 3, 4, 5]
    assert harness.stats()["clients"] == 2


def test_a_thousand_connect_disconnect_cycles_leak_nothing(harness_factory):
    harness = harness_factory()

    def cycles(count):
        for i in range(count):
            sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
            sock.connect(harness.path)
            if i % 3 == 0:
                sock.sendall(b'{"cmd":"watch","raw":true}\n{"cmd":"ping"}\n')
            if i % 3 == 1:
                sock.recv(100)  # wait for HELLO
            sock.close()
        while harness.stats()["clients"]:
            time.sleep(0.01)

    cycles(100)
    fds, rss = harness.fd_count(), harness.rss_kib()
    cycles(1000)
    assert harness.fd_count() == fds
    if not harness.sanitized():
        assert harness.rss_kib() <= rss + 256, (rss, harness.rss_kib())
    assert harness.stats()["accepted"] == 1100


def test_decimation_and_raw_values(harness_factory, connect):
    harness = harness_factory("--rate", "1000")
    client = connect(harness.path)
    client.json()
    client.send('{"cmd":"watch","rate_hz":10,"raw":true}\n')
    watch = client.until("WATCH")[-1]
    assert watch["decimation"] == 100 and watch["rate_hz"] == 10 and watch["raw"]
    assert harness.command("publish 1000") == "ok"
    readings = [client.json() for _ in range(10)]
    assert [r["seq"] for r in readings] == list(range(1, 1001, 100))
    for r in readings:
        assert abs(r["x"] - expected_x(r["seq"])) < 1e-6
        assert abs(r["raw_x"] - (r["x"] + 0.5)) < 1e-6
        assert r["counts"] == [r["seq"] % 32768, -1, 16400]


def test_binary_records_decode(harness_factory, connect):
    harness = harness_factory()
    client = connect(harness.path)
    client.json()
    client.send('{"cmd":"watch","format":"binary","raw":true}\n')
    assert client.until("WATCH")[-1]["format"] == "binary"
    assert harness.command("publish 3") == "ok"
    assert harness.command("calibrate cal-7") == "ok"
    data = b""
    while len(data) < 3 * 56 + 8:
        data += client.sock.recv(65536)
    for seq in (1, 2, 3):
        magic, version, kind, length, reserved = struct.unpack_from("<2sBBHH", data)
        assert (magic, version, kind, length, reserved) == (b"AC", 1, 2, 56, 0)
        got = struct.unpack_from("<Qq3f3f3hH", data, 8)
        assert got[0] == seq
        assert abs(got[2] - expected_x(seq)) < 1e-6 and abs(got[4] - 9.80665) < 1e-5
        assert abs(got[5] - (expected_x(seq) + 0.5)) < 1e-6
        assert got[8:11] == (seq, -1, 16400)
        data = data[length:]
    while len(data) < 8 or len(data) < struct.unpack_from("<H", data, 4)[0]:
        data += client.sock.recv(65536)
    assert data[3] == 3  # a TEXT record carries the CALIBRATION message
    assert b'"class":"CALIBRATION"' in data and b'"cal-7"' in data


def test_socket_is_0660_and_in_its_group(harness_factory):
    # No accelcal group on a test box; "daemon" stands in for it.
    harness = harness_factory("--group", "daemon")
    st = os.stat(harness.path)
    assert stat.S_ISSOCK(st.st_mode)
    assert stat.S_IMODE(st.st_mode) == 0o660
    assert st.st_gid == 1


def test_peer_credentials_are_logged_at_debug(harness_factory, connect):
    harness = harness_factory("--log-level", "debug")
    client = connect(harness.path)
    client.json()
    harness.stats()  # a round trip: the accept has been logged
    assert f"pid {os.getpid()} uid {os.getuid()} gid {os.getgid()}" in harness.log()


def test_socket_activation(harness_factory, connect, tmp_path):
    harness = harness_factory(activate=True)
    deadline = time.monotonic() + 10
    while not os.path.exists(harness.path) and time.monotonic() < deadline:
        time.sleep(0.01)
    # Connecting before the daemon runs is the point of socket activation.
    client = connect(harness.path)
    hello = client.json()
    assert hello["class"] == "HELLO" and hello["proto"] == 1
    assert harness.proc.stdout.readline().strip() == f"ready {harness.path}"
    assert harness.command("publish 2") == "ok"
    assert [client.json()["seq"] for _ in range(2)] == [1, 2]

