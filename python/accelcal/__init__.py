# SPDX-License-Identifier: LGPL-2.1-or-later
"""Readings from accelcald's socket (docs/socket-protocol.md).

    import accelcal
    with accelcal.Client() as client:
        for r in client:
            print(r.seq, r.x, r.y, r.z)

asyncio:

    async with accelcal.AsyncClient(rate_hz=10) as client:
        async for r in client:
            ...

gyro=True adds the gyroscope's angular rate (Reading.gyro, rad/s) on a
device that has one (Info.has_gyro); gyro_raw=True adds it uncorrected as
well, nothing subtracted (Reading.gyro_raw, rad/s, and Reading.gcounts), and
brings Reading.gyro with it.

The address is a socket path or tcp:HOST:PORT; by default $ACCELCAL_SOCKET,
else /run/accelcal/readings.sock.  A client reconnects when the daemon
restarts (reconnect=False turns that off) and ignores members and messages
it does not know, as the protocol's compatibility rule asks.  A peer that
does not greet with HELLO within 5 s, or greets with something else, is not
accelcald: NotAccelcaldError (a ProtocolError) says so in one line.
"""
from __future__ import annotations

import asyncio
import collections
import socket
import time
from typing import AsyncIterator, Iterator, Optional

from ._protocol import (DEFAULT_SOCKET, HELLO_TIMEOUT_MS, PROTOCOL, Decoder, Info,
                        NotAccelcaldError, ProtocolError, Reading, default_address,
                        parse_address, watch_command)

__all__ = ["AsyncClient", "Client", "DEFAULT_SOCKET", "Info", "NotAccelcaldError", "PROTOCOL",
           "ProtocolError", "Reading"]
__version__ = "0.1.0"

_BACKOFF_FIRST = 0.1
_BACKOFF_MAX = 2.0
_CHUNK = 65536


def _explained(error: OSError, target) -> OSError:
    """The connection error to raise: a refused permission says which
    socket and what grants it (the bare errno names neither)."""
    if isinstance(error, PermissionError):
        return PermissionError(error.errno,
                               f"Permission denied on {target}: reading accelcald's socket needs "
                               "membership of group accelcal (ask an administrator to add you, "
                               "then log in again)")
    return error


class _Settings:
    def __init__(self, address: Optional[str], rate_hz: Optional[float], raw: bool,
                 binary: bool, temperature: bool, latency_ms: Optional[int],
                 reconnect: bool, gyro: bool, gyro_raw: bool) -> None:
        self.address = address or default_address()
        self.family, self.target = parse_address(self.address)
        self.rate_hz, self.raw, self.binary = rate_hz, raw, binary
        self.temperature, self.latency_ms, self.reconnect = temperature, latency_ms, reconnect
        self.gyro, self.gyro_raw = gyro, gyro_raw

    def watch(self) -> Optional[bytes]:
        """The watch command to send after HELLO; None for the defaults."""
        if not (self.rate_hz or self.raw or self.binary or self.temperature or self.latency_ms
                or self.gyro or self.gyro_raw):
            return None
        return watch_command(self.rate_hz, self.raw, self.binary, self.temperature,
                             self.latency_ms, self.gyro, self.gyro_raw)


class _Base:
    """What the blocking and the asyncio client share: settings, the
    decoder, readings decoded but not yet read, the back-off."""

    def __init__(self, address: Optional[str], rate_hz: Optional[float], raw: bool,
                 binary: bool, temperature: bool, latency_ms: Optional[int],
                 reconnect: bool, gyro: bool, gyro_raw: bool) -> None:
        self._settings = _Settings(address, rate_hz, raw, binary, temperature, latency_ms,
                                   reconnect, gyro, gyro_raw)
        #: what the daemon announced (HELLO, CALIBRATION, DEVICE, WATCH)
        self.info = Info()
        self._decoder = Decoder(self.info, self._settings.watch() is not None)
        self._pending: collections.deque[Reading] = collections.deque()
        self._backoff = _BACKOFF_FIRST
        self._closed = False
        #: when the open connection's HELLO is overdue (monotonic seconds)
        self._hello_deadline: Optional[float] = None

    @property
    def address(self) -> str:
        return self._settings.address

    def _check_open(self) -> None:
        if self._closed:
            raise ValueError("the client is closed")

    def _next_backoff(self) -> float:
        delay = self._backoff
        self._backoff = min(self._backoff * 2, _BACKOFF_MAX)
        return delay

    def _connected(self) -> None:
        """A connection is open: its HELLO is due within the timeout."""
        self._decoder.reset()
        self._hello_deadline = time.monotonic() + HELLO_TIMEOUT_MS / 1000

    def _hello_left(self) -> Optional[float]:
        """Seconds left for the open connection's HELLO; None once it is in."""
        if self._decoder.hello or self._hello_deadline is None:
            return None
        return max(0.0, self._hello_deadline - time.monotonic())

    def _not_accelcald(self, why: str) -> NotAccelcaldError:
        """Closes the client: the peer will not turn into accelcald."""
        self._closed = True
        return NotAccelcaldError(f"{self.address} is not accelcald's readings socket: {why}")

    def _no_hello(self) -> NotAccelcaldError:
        return self._not_accelcald(f"no HELLO within {HELLO_TIMEOUT_MS / 1000:g} s")

    def _received(self, data: bytes) -> Optional[bytes]:
        """Decodes `data` (empty: the daemon closed the connection); returns
        the watch command to send when it brought this connection's HELLO.
        Raises ProtocolError for a protocol this module does not know,
        ConnectionResetError for a lost connection or lost framing."""
        if not data:
            raise ConnectionResetError("accelcald closed the connection")
        had_hello = self._decoder.hello
        try:
            self._pending.extend(self._decoder.feed(data))
        except NotAccelcaldError as e:
            raise self._not_accelcald(str(e)) from None
        except ProtocolError:
            self._closed = True
            raise
        if self._decoder.hello and not had_hello:
            self._backoff = _BACKOFF_FIRST
            return self._settings.watch()
        return None

    def _reconnects(self) -> bool:
        """After a lost connection: whether to try again (after the next
        backoff); without reconnect the client is closed."""
        if not self._settings.reconnect:
            self._closed = True
        return not self._closed


class Client(_Base):
    """A blocking client: iterate over it, or call read()."""

    def __init__(self, address: Optional[str] = None, *, rate_hz: Optional[float] = None,
                 raw: bool = False, binary: bool = False, temperature: bool = False,
                 latency_ms: Optional[int] = None, reconnect: bool = True,
                 timeout: Optional[float] = None, gyro: bool = False,
                 gyro_raw: bool = False) -> None:
        super().__init__(address, rate_hz, raw, binary, temperature, latency_ms, reconnect,
                         gyro, gyro_raw)
        #: seconds a read may wait (None: for ever)
        self.timeout = timeout
        self._sock: Optional[socket.socket] = None

    def connect(self, timeout: Optional[float] = None) -> "Client":
        """Connects (retrying while reconnect is on) until HELLO is in."""
        deadline = None if timeout is None else time.monotonic() + timeout
        while self._sock is None or not self._decoder.hello:
            self._step(deadline)
        return self

    def read(self, timeout: Optional[float] = None) -> Optional[Reading]:
        """The next reading, or None when `timeout` (default: self.timeout)
        passes first."""
        self._check_open()
        timeout = self.timeout if timeout is None else timeout
        deadline = None if timeout is None else time.monotonic() + timeout
        while not self._pending:
            try:
                self._step(deadline)
            except TimeoutError:
                return None
        return self._pending.popleft()

    def fileno(self) -> int:
        """The socket, for select(); it changes when the client reconnects."""
        return self._sock.fileno() if self._sock else -1

    def close(self) -> None:
        self._closed = True
        self._drop()

    def __enter__(self) -> "Client":
        return self.connect(self.timeout)

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __iter__(self) -> Iterator[Reading]:
        while not self._closed:
            reading = self.read()
            if reading is None:
                return
            yield reading

    def _drop(self) -> None:
        if self._sock is not None:
            self._sock.close()
        self._sock = None

    @staticmethod
    def _left(deadline: Optional[float]) -> Optional[float]:
        if deadline is None:
            return None
        left = deadline - time.monotonic()
        if left <= 0:
            raise TimeoutError("accelcald did not answer in time")
        return left

    def _open(self, deadline: Optional[float]) -> None:
        s = self._settings
        try:
            if s.family == "unix":
                sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
                try:
                    sock.settimeout(self._left(deadline))
                    sock.connect(s.target)
                except BaseException:
                    sock.close()
                    raise
            else:
                sock = socket.create_connection(s.target, timeout=self._left(deadline))
                sock.setsockopt(socket.SOL_SOCKET, socket.SO_KEEPALIVE, 1)
        except OSError as e:
            if not s.reconnect:
                raise _explained(e, s.target) from None
            left = self._left(deadline)
            delay = self._next_backoff()
            time.sleep(delay if left is None else min(delay, left))
            return
        self._sock = sock
        self._connected()

    def _step(self, deadline: Optional[float]) -> None:
        self._check_open()
        if self._sock is None:
            self._open(deadline)
            return
        timeout = self._left(deadline)
        hello_left = self._hello_left()
        if hello_left is not None and (timeout is None or hello_left < timeout):
            timeout = hello_left
        self._sock.settimeout(timeout)
        try:
            data = self._sock.recv(_CHUNK)
        except socket.timeout:
            if self._hello_left() == 0:
                self._drop()
                raise self._no_hello() from None
            raise TimeoutError("no reading in time") from None
        except OSError:
            data = b""
        try:
            command = self._received(data)
        except ConnectionResetError:
            self._drop()
            if not self._reconnects():
                raise
            time.sleep(self._next_backoff())
            return
        except ProtocolError:
            self._drop()
            raise
        if command:
            self._sock.sendall(command)


class AsyncClient(_Base):
    """The asyncio client: `async with`, `async for`, or `await read()`."""

    def __init__(self, address: Optional[str] = None, *, rate_hz: Optional[float] = None,
                 raw: bool = False, binary: bool = False, temperature: bool = False,
                 latency_ms: Optional[int] = None, reconnect: bool = True,
                 gyro: bool = False, gyro_raw: bool = False) -> None:
        super().__init__(address, rate_hz, raw, binary, temperature, latency_ms, reconnect,
                         gyro, gyro_raw)
        self._reader: Optional[asyncio.StreamReader] = None
        self._writer: Optional[asyncio.StreamWriter] = None

    async def connect(self) -> "AsyncClient":
        while self._reader is None or not self._decoder.hello:
            await self._step()
        return self

    async def read(self) -> Reading:
        """The next reading (wrap in asyncio.wait_for() for a timeout)."""
        self._check_open()
        while not self._pending:
            await self._step()
        return self._pending.popleft()

    async def close(self) -> None:
        self._closed = True
        await self._drop()

    async def __aenter__(self) -> "AsyncClient":
        return await self.connect()

    async def __aexit__(self, *exc: object) -> None:
        await self.close()

    def __aiter__(self) -> AsyncIterator[Reading]:
        return self._iterate()

    async def _iterate(self) -> AsyncIterator[Reading]:
        while not self._closed:
            yield await self.read()

    async def _drop(self) -> None:
        writer, self._reader, self._writer = self._writer, None, None
        if writer is not None:
            writer.close()
            try:
                await writer.wait_closed()
            except OSError:
                pass

    async def _open(self) -> None:
        s = self._settings
        try:
            if s.family == "unix":
                self._reader, self._writer = await asyncio.open_unix_connection(
                    s.target, limit=_CHUNK)
            else:
                host, port = s.target
                self._reader, self._writer = await asyncio.open_connection(host, port,
                                                                           limit=_CHUNK)
        except OSError as e:
            if not s.reconnect:
                raise _explained(e, s.target) from None
            await asyncio.sleep(self._next_backoff())
            return
        self._connected()

    async def _step(self) -> None:
        self._check_open()
        if self._reader is None:
            await self._open()
            return
        hello_left = self._hello_left()
        try:
            if hello_left is None:
                data = await self._reader.read(_CHUNK)
            else:
                data = await asyncio.wait_for(self._reader.read(_CHUNK), hello_left)
        except asyncio.TimeoutError:
            await self._drop()
            raise self._no_hello() from None
        except OSError:
            data = b""
        try:
            command = self._received(data)
        except ConnectionResetError:
            await self._drop()
            if not self._reconnects():
                raise
            await asyncio.sleep(self._next_backoff())
            return
        except ProtocolError:
            await self._drop()
            raise
        if command and self._writer is not None:
            self._writer.write(command)
            await self._writer.drain()
