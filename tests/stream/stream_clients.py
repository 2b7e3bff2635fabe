# SPDX-License-Identifier: LGPL-2.1-or-later
"""Many real clients read at once from one selector, as fast as they can."""
import re
import selectors
import socket
import time

ACCEL = re.compile(rb'^\{"class":"ACCEL","seq":(\d+),')


def connect_many(path, count):
    socks = []
    for _ in range(count):
        sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        sock.connect(path)
        sock.setblocking(False)
        socks.append(sock)
    return socks


def read_in_order(socks, wanted, first_seq=None, on_first=None, patience=60):
    """Reads until every client has `wanted` readings after its HELLO.

    Fails on anything else than HELLO then consecutive ACCEL lines (a DROPPED
    means a client that kept up lost readings).  `first_seq`: the seq the
    first reading must have (None: wherever the client joined the stream).
    `on_first(line)` checks each client's first reading."""
    selector = selectors.DefaultSelector()
    state = {}
    for sock in socks:
        selector.register(sock, selectors.EVENT_READ)
        state[sock] = {"buffer": b"", "hello": False, "next": first_seq, "count": 0}
    pending = set(socks)
    deadline = time.monotonic() + patience
    while pending and time.monotonic() < deadline:
        for key, _ in selector.select(timeout=1):
            sock = key.fileobj
            data = sock.recv(1 << 20)
            assert data, "the server closed a healthy client"
            s = state[sock]
            lines = (s["buffer"] + data).split(b"\n")
            s["buffer"] = lines.pop()
            for line in lines:
                if not s["hello"]:
                    assert line.startswith(b'{"class":"HELLO","proto":1,'), line
                    s["hello"] = True
                    continue
                match = ACCEL.match(line)
                assert match, line
                seq = int(match.group(1))
                assert s["next"] is None or seq == s["next"], "reading missing or out of order"
                if s["count"] == 0 and on_first:
                    on_first(line)
                s["next"] = seq + 1
                s["count"] += 1
            if s["count"] >= wanted:
                pending.discard(sock)
    selector.close()
    assert not pending, f"{len(pending)} clients got fewer than {wanted} readings"
