# SPDX-License-Identifier: LGPL-2.1-or-later
"""The readings-socket protocol (docs/socket-protocol.md) without I/O: a
decoder fed the bytes the daemon sent, and the watch command.  The blocking
and the asyncio clients share it."""
from __future__ import annotations

import dataclasses
import json
import math
import os
import struct
from dataclasses import dataclass, field
from typing import Any, Dict, Iterator, Optional, Tuple

# The wire format of include/accelcal/wire.h (the one definition, which the
# daemon and libaccelcal compile), spelled for Python: each name below is the
# header's ACCELCAL_WIRE_<NAME>, and tests/client/test_wire_header.py holds
# every number here to it.
PROTOCOL = 1
PROTOCOL_MINOR = 4
DEFAULT_SOCKET = "/run/accelcal/readings.sock"
SOCKET_ENV = "ACCELCAL_SOCKET"
# The longest line held: the daemon's are a few hundred bytes, none over 8 KiB.
MAX_LINE = 16384
# A peer that greets with anything but HELLO, or not within this time, is not
# accelcald.
HELLO_TIMEOUT_MS = 5000
MAGIC = b"AC"
BINARY_VERSION = 1

# Binary records: the header, then each type's fields (offsets in wire.h).
_HEADER = struct.Struct("<2sBBHH")
_ACCEL = struct.Struct("<Qq3f")
_ACCEL_RAW = struct.Struct("<Qq3f3f3hH")
_ACCEL_TEMP = struct.Struct("<Qq3ff")
_ACCEL_RAW_TEMP = struct.Struct("<Qq3f3f3hHf")
_TYPE_ACCEL, _TYPE_ACCEL_RAW, _TYPE_TEXT = 1, 2, 3
_TYPE_ACCEL_TEMP, _TYPE_ACCEL_RAW_TEMP = 4, 5
# Types 6-9: types 1, 2, 4 and 5 with f32 gx, gy, gz appended (minor 3).
_GYRO_TYPES = {6: _TYPE_ACCEL, 7: _TYPE_ACCEL_RAW, 8: _TYPE_ACCEL_TEMP, 9: _TYPE_ACCEL_RAW_TEMP}
_ACCEL_TYPES = (_TYPE_ACCEL, _TYPE_ACCEL_RAW, _TYPE_ACCEL_TEMP, _TYPE_ACCEL_RAW_TEMP,
                *_GYRO_TYPES)
# Each reading record's fields after the header, by type.
RECORDS = {_TYPE_ACCEL: _ACCEL, _TYPE_ACCEL_RAW: _ACCEL_RAW, _TYPE_ACCEL_TEMP: _ACCEL_TEMP,
           _TYPE_ACCEL_RAW_TEMP: _ACCEL_RAW_TEMP}
RECORDS.update({kind: struct.Struct(RECORDS[base].format + "3f")
                for kind, base in _GYRO_TYPES.items()})
# Types 10-13: types 6-9 with the gyro uncorrected appended as ACCEL_RAW's
# raw part is, f32 graw_x, graw_y, graw_z, i16 gcounts x, y, z, u16 pad (minor 4).
_GYRO_RAW_PART = struct.Struct("<3f3hH")
_GYRO_RAW_TYPES = {10: 6, 11: 7, 12: 8, 13: 9}
_ACCEL_TYPES += tuple(_GYRO_RAW_TYPES)
RECORDS.update({kind: struct.Struct(RECORDS[base].format + _GYRO_RAW_PART.format[1:])
                for kind, base in _GYRO_RAW_TYPES.items()})


class ProtocolError(Exception):
    """The peer does not speak this module's protocol: a daemon of another
    major version, or something that is not accelcald (NotAccelcaldError)."""


class NotAccelcaldError(ProtocolError):
    """The peer did not greet with HELLO: a wrong socket path, or another
    service listening on it."""


@dataclass(frozen=True, slots=True)
class Reading:
    """One reading: corrected x, y, z in m/s^2 (A = S (V - O))."""

    seq: int
    t_ns: int
    x: float
    y: float
    z: float
    #: V = counts x scale, m/s^2, with raw=True
    raw: Optional[Tuple[float, float, float]] = None
    counts: Optional[Tuple[int, int, int]] = None
    #: chip temperature, degrees C, where the daemon sends it (temperature=True)
    temp_c: Optional[float] = None
    #: readings the daemon dropped for this client just before this one
    dropped: int = 0
    #: the first reading of a (new) connection: the daemon (re)started
    connected: bool = False
    #: the calibration or the device changed since the previous reading
    info_changed: bool = False
    #: angular rate about x, y, z, rad/s, its calibrated bias removed, with
    #: gyro=True on a device with a gyro (the same sample as x, y, z)
    gyro: Optional[Tuple[float, float, float]] = None
    #: the same angular rate uncorrected, gcounts x in_anglvel_scale, rad/s,
    #: nothing subtracted, with gyro_raw=True on a device with a gyro
    gyro_raw: Optional[Tuple[float, float, float]] = None
    #: the gyro's registers, with gyro_raw=True
    gcounts: Optional[Tuple[int, int, int]] = None


@dataclass(slots=True)
class Info:
    """What the daemon announced: HELLO, then CALIBRATION, DEVICE, WATCH."""

    proto: int = 0
    proto_minor: int = 0
    version: str = ""
    device: str = ""
    state: str = ""
    #: clock of t_ns ("realtime"); "" from daemons that do not say
    clock: str = ""
    calibrated: bool = False
    calibration_id: Optional[str] = None
    rate_hz: float = 0.0
    client_rate_hz: float = 0.0
    format: str = "json"
    raw: bool = False
    decimation: int = 1
    #: temp_c granted (watch "temp")
    temperature: bool = False
    #: the device has a die temperature channel (HELLO/DEVICE "temperature"):
    #: Client(temperature=True) then gets temp_c; False where the daemon
    #: does not say (before protocol minor 2)
    has_temperature: bool = False
    #: latency granted, ms; None if the daemon did not say
    latency_ms: Optional[int] = None
    connections: int = 0
    dropped: int = 0
    protocol_errors: int = 0
    #: gx, gy, gz granted (watch "gyro")
    gyro: bool = False
    #: the device has a gyro that accelcald reads (HELLO/DEVICE "gyroscope"):
    #: Client(gyro=True) then gets Reading.gyro; False before protocol minor 3
    has_gyro: bool = False
    #: graw_x ... and gcounts granted (watch "gyro_raw"; protocol minor 4)
    gyro_raw: bool = False
    #: the last HELLO as sent, members this module does not know included
    hello: Dict[str, Any] = field(default_factory=dict)


def default_address() -> str:
    return os.environ.get(SOCKET_ENV) or DEFAULT_SOCKET


def parse_address(address: str) -> Tuple[str, Any]:
    """("unix", path) or ("tcp", (host, port)) for a path or tcp:HOST:PORT."""
    if not address.startswith("tcp:"):
        if address.startswith("@"):
            return "unix", "\0" + address[1:]
        return "unix", address
    host, sep, port = address[4:].rpartition(":")
    if not sep or not host or not port.isdigit():
        raise ValueError(f"not tcp:HOST:PORT: {address!r}")
    if host.startswith("[") and host.endswith("]"):
        host = host[1:-1]
    return "tcp", (host, int(port))


def _number(value: Any) -> Optional[float]:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    return float(value)


def _finite(value: float) -> Optional[float]:
    """A binary record's temperature: NaN (the device has none) is None."""
    return value if math.isfinite(value) else None


def _text(value: Any, limit: int = 128) -> str:
    """A string from the daemon, safe to print: no control characters."""
    if not isinstance(value, str):
        return ""
    return "".join("?" if ord(c) < 0x20 or ord(c) == 0x7F else c for c in value[:limit])


def watch_command(rate_hz: Optional[float], raw: bool, binary: bool,
                  temperature: bool, latency_ms: Optional[int], gyro: bool = False,
                  gyro_raw: bool = False) -> bytes:
    """The watch command for these settings.  "temp", "gyro", "gyro_raw"
    and "latency_ms" go out only when asked for: daemons that do not offer
    them ignore them."""
    command: Dict[str, Any] = {"cmd": "watch", "enable": True, "rate_hz": rate_hz or 0, "raw": raw,
                     "format": "binary" if binary else "json"}
    if temperature:
        command["temp"] = True
    if gyro:
        command["gyro"] = True
    if gyro_raw:
        command["gyro_raw"] = True
    if latency_ms:
        command["latency_ms"] = int(latency_ms)
    return json.dumps(command, separators=(",", ":")).encode() + b"\n"


class Decoder:
    """Bytes in, readings out; control messages update `info`."""

    def __init__(self, info: Info, watch_after_hello: bool = False) -> None:
        self.info = info
        #: the client sends a watch command on each HELLO
        self.watch_after_hello = watch_after_hello
        self.hello = False
        self._buffer = bytearray()
        self._binary = False
        self._skip = 0
        self._discarding = False
        self._dropped = 0
        self._connected = False
        self._changed = False
        #: a watch command went out with the HELLO: readings before its
        #: WATCH reply are not in this client's settings (rate, raw)
        self.awaiting_watch = False

    def reset(self) -> None:
        """A new connection: JSON again, nothing of the old one."""
        self.__init__(self.info, self.watch_after_hello)  # type: ignore[misc]

    def feed(self, data: bytes) -> Iterator[Reading]:
        self._buffer += data
        while True:
            reading = self._next()
            if reading is None:
                return
            if reading is not _CONTROL:
                yield reading

    def _next(self) -> Any:
        buf = self._buffer
        if self._skip:
            n = min(self._skip, len(buf))
            del buf[:n]
            self._skip -= n
            return _CONTROL if n else None
        if not self._binary:
            nl = buf.find(b"\n")
            if nl < 0:
                if len(buf) > MAX_LINE:
                    if not self.hello:
                        raise NotAccelcaldError("its first line is longer than any greeting")
                    if not self._discarding:
                        self.info.protocol_errors += 1
                    self._discarding = True
                    buf.clear()
                return None
            line = bytes(buf[:nl]).rstrip(b"\r")
            del buf[:nl + 1]
            if self._discarding:
                self._discarding = False
                return _CONTROL
            if not line:
                return _CONTROL
            return self._message(line)
        if len(buf) < _HEADER.size:
            return None
        magic, version, kind, length, _ = _HEADER.unpack_from(buf)
        if (magic != MAGIC or version != BINARY_VERSION or length < _HEADER.size
                or (kind in RECORDS and length < _HEADER.size + RECORDS[kind].size)):
            self.info.protocol_errors += 1
            buf.clear()
            raise ConnectionResetError("binary framing lost")
        if length > MAX_LINE:
            if kind == _TYPE_TEXT:
                self.info.protocol_errors += 1
            self._skip = length
            return _CONTROL
        if len(buf) < length:
            return None
        record = bytes(buf[:length])
        del buf[:length]
        if kind in _ACCEL_TYPES and self.awaiting_watch:
            return _CONTROL
        if kind in _GYRO_RAW_TYPES:
            base = _GYRO_RAW_TYPES[kind]
            reading = self._gyro_record(base, record[:_HEADER.size + RECORDS[base].size])
            fx, fy, fz, cx, cy, cz, _ = _GYRO_RAW_PART.unpack_from(
                record, _HEADER.size + RECORDS[base].size)
            return _with_gyro_raw(reading, (fx, fy, fz), (cx, cy, cz))
        if kind in _GYRO_TYPES:
            return self._gyro_record(kind, record)
        if kind in _ACCEL_TYPES:
            return self._binary_accel(kind, record)
        if kind == _TYPE_TEXT:
            return self._message(record[8:])
        return _CONTROL  # a newer daemon's record type: skipped by its length

    def _gyro_record(self, kind: int, record: bytes) -> Reading:
        """Types 6-9: the record they extend, then gx, gy, gz."""
        base = _GYRO_TYPES[kind]
        reading = self._binary_accel(base, record[:_HEADER.size + RECORDS[base].size])
        gyro = struct.unpack_from("<3f", record, _HEADER.size + RECORDS[base].size)
        return dataclasses.replace(reading, gyro=_finite_vector(gyro))

    def _binary_accel(self, kind: int, record: bytes) -> Reading:
        if kind == _TYPE_ACCEL:
            seq, t_ns, x, y, z = _ACCEL.unpack_from(record, 8)
            return self._reading(Reading(seq, t_ns, x, y, z))
        if kind == _TYPE_ACCEL_RAW:
            seq, t_ns, x, y, z, rx, ry, rz, cx, cy, cz, _ = _ACCEL_RAW.unpack_from(record, 8)
            return self._reading(Reading(seq, t_ns, x, y, z, (rx, ry, rz), (cx, cy, cz)))
        if kind == _TYPE_ACCEL_TEMP:
            seq, t_ns, x, y, z, temp = _ACCEL_TEMP.unpack_from(record, 8)
            return self._reading(Reading(seq, t_ns, x, y, z, temp_c=_finite(temp)))
        if kind == _TYPE_ACCEL_RAW_TEMP:
            (seq, t_ns, x, y, z, rx, ry, rz, cx, cy, cz, _,
             temp) = _ACCEL_RAW_TEMP.unpack_from(record, 8)
            return self._reading(Reading(seq, t_ns, x, y, z, (rx, ry, rz), (cx, cy, cz),
                                         _finite(temp)))
        raise AssertionError(kind)

    def _reading(self, reading: Reading) -> Reading:
        if self._dropped or self._connected or self._changed:
            reading = dataclasses.replace(reading, dropped=self._dropped,
                                          connected=self._connected, info_changed=self._changed)
            self._dropped, self._connected, self._changed = 0, False, False
        return reading

    def _message(self, text: bytes) -> Any:
        try:
            message = json.loads(text)
        except (ValueError, RecursionError):
            message = None
        if not isinstance(message, dict) or not isinstance(message.get("class"), str):
            self.info.protocol_errors += 1
            if not self.hello:
                raise NotAccelcaldError("its first line is not a JSON message")
            return _CONTROL
        kind = message["class"]
        if not self.hello and kind != "HELLO":
            raise NotAccelcaldError(f"it sent {_text(kind, 16)!r} before HELLO")
        if kind == "ACCEL":
            return _CONTROL if self.awaiting_watch else self._accel(message)
        info = self.info
        if kind == "HELLO":
            if message.get("proto") != PROTOCOL:
                proto = message.get("proto")
                info.proto = proto if isinstance(proto, int) else 0
                raise ProtocolError(f"protocol {message.get('proto')!r} is not {PROTOCOL}")
            info.hello = message
            info.proto = PROTOCOL
            minor = message.get("proto_minor")
            info.proto_minor = minor if isinstance(minor, int) and not isinstance(minor, bool) else 0
            info.version = _text(message.get("version"))
            info.clock = _text(message.get("clock"))
            info.state = ""
            info.latency_ms = None
            info.temperature = False
            info.has_temperature = False
            info.gyro = False
            info.has_gyro = False
            info.gyro_raw = False
            info.decimation = 1
            self._device(message)
            self._calibration(message)
            self._view(message)
            if not self.hello:
                self.hello = True
                self.awaiting_watch = self.watch_after_hello
                self._connected = True
                info.connections += 1
        elif kind == "WATCH":
            self._view(message)
            self.awaiting_watch = False
            if message.get("format") in ("json", "binary"):
                # The WATCH reply is the last message in the old format.
                self._binary = message["format"] == "binary"
        elif kind == "DROPPED":
            count = message.get("count")
            if isinstance(count, int) and not isinstance(count, bool) and count >= 0:
                self._dropped += count
                info.dropped += count
        elif kind == "CALIBRATION":
            self._calibration(message)
            self._changed = True
        elif kind == "DEVICE":
            self._device(message)
            self._changed = True
        # PONG, ERROR and classes of newer daemons: nothing to do.
        return _CONTROL

    def _accel(self, m: Dict[str, Any]) -> Any:
        seq, t_ns = m.get("seq"), m.get("t_ns")
        xyz = [_axis(m[k]) if k in m else None for k in ("x", "y", "z")]
        if (not isinstance(seq, int) or not isinstance(t_ns, int) or isinstance(seq, bool)
                or any(v is None for v in xyz)):
            self.info.protocol_errors += 1
            return _CONTROL
        raw = None
        raw_xyz = [_axis(m[k]) if k in m else None for k in ("raw_x", "raw_y", "raw_z")]
        if all(v is not None for v in raw_xyz):
            raw = (raw_xyz[0], raw_xyz[1], raw_xyz[2])
        counts = _counts(m.get("counts"))
        temp = _number(m.get("temp_c"))
        gyro = [_number(m.get(k)) for k in ("gx", "gy", "gz")]
        temp_c = temp if temp is not None and math.isfinite(temp) else None
        reading = self._reading(Reading(seq, t_ns, xyz[0], xyz[1], xyz[2],  # type: ignore[arg-type]
                                        raw, counts, temp_c, gyro=_finite_vector(gyro)))
        gcounts = _counts(m.get("gcounts"))
        if gcounts is None:
            return reading
        return _with_gyro_raw(reading, [_number(m.get(k)) for k in ("graw_x", "graw_y", "graw_z")],
                              gcounts)

    def _device(self, m: Dict[str, Any]) -> None:
        if "device" in m:
            self.info.device = _text(m["device"], 64)
        if "state" in m:
            self.info.state = _text(m["state"], 32)
        rate = _number(m.get("rate_hz"))
        if rate is not None and rate >= 0:
            self.info.rate_hz = rate
            self.info.client_rate_hz = rate / max(self.info.decimation, 1)
        if isinstance(m.get("temperature"), bool):
            self.info.has_temperature = m["temperature"]
        if isinstance(m.get("gyroscope"), bool):
            self.info.has_gyro = m["gyroscope"]

    def _calibration(self, m: Dict[str, Any]) -> None:
        if isinstance(m.get("calibrated"), bool):
            self.info.calibrated = m["calibrated"]
        if "calibration_id" in m:
            cid = m["calibration_id"]
            self.info.calibration_id = _text(cid) if isinstance(cid, str) else None

    def _view(self, m: Dict[str, Any]) -> None:
        info = self.info
        if m.get("format") in ("json", "binary"):
            info.format = m["format"]
        if isinstance(m.get("raw"), bool):
            info.raw = m["raw"]
        if isinstance(m.get("temp"), bool):
            info.temperature = m["temp"]
        if isinstance(m.get("gyro"), bool):
            info.gyro = m["gyro"]
        if isinstance(m.get("gyro_raw"), bool):
            info.gyro_raw = m["gyro_raw"]
        decimation = m.get("decimation")
        if isinstance(decimation, int) and not isinstance(decimation, bool) and decimation >= 1:
            info.decimation = decimation
        latency = m.get("latency_ms")
        if isinstance(latency, (int, float)) and not isinstance(latency, bool) and latency >= 0:
            info.latency_ms = int(latency)
        info.client_rate_hz = info.rate_hz / info.decimation


def _counts(value: Any) -> Optional[Tuple[int, int, int]]:
    """A chip's three registers (counts, gcounts); None for anything else."""
    if (isinstance(value, list) and len(value) == 3
            and all(isinstance(c, int) and not isinstance(c, bool) for c in value)):
        return (value[0], value[1], value[2])
    return None


def _with_gyro_raw(reading: Reading, graw: Any, gcounts: Tuple[int, int, int]) -> Reading:
    """`reading` with the gyro uncorrected, when it is there (NaN or null:
    the device has no gyro)."""
    rates = _finite_vector(graw)
    if rates is None:
        return reading
    return dataclasses.replace(reading, gyro_raw=rates, gcounts=gcounts)


def _finite_vector(values: Any) -> Optional[Tuple[float, float, float]]:
    """Three finite numbers as a tuple; None otherwise (null or NaN: the
    device has no gyro)."""
    if all(v is not None and math.isfinite(v) for v in values):
        return (values[0], values[1], values[2])
    return None


def _axis(value: Any) -> Optional[float]:
    """An axis value: a number, or null for one the daemon could not spell."""
    if value is None:
        return math.nan
    return _number(value)


_CONTROL = object()
