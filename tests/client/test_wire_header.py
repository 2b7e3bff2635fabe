# SPDX-License-Identifier: LGPL-2.1-or-later
"""The Python module's wire format is include/accelcal/wire.h's: every
ACCELCAL_WIRE_* number the header defines is read from it here and compared
with the module's, record layouts included, so that a change to the protocol
that misses one side fails.  (The daemon and libaccelcal compile the header
itself.)"""
import math
import os
import re
import struct

import pytest

from accelcal import _protocol as p

HEADER = os.path.join(os.environ.get("ACCELCAL_SOURCE_ROOT",
                                     os.path.join(os.path.dirname(__file__), "..", "..")),
                      "include", "accelcal", "wire.h")


def wire_constants():
    """NAME -> value of every `#define ACCELCAL_WIRE_NAME value` (a number, a
    character or a string literal)."""
    constants = {}
    with open(HEADER, encoding="utf-8") as header:
        for line in header:
            m = re.match(r"#define ACCELCAL_WIRE_(\w+)\s+(\S+)", line)
            if not m:
                continue
            name, value = m.groups()
            if value.startswith('"'):
                constants[name] = value.strip('"')
            elif value.startswith("'"):
                constants[name] = ord(value.strip("'"))
            else:
                constants[name] = int(value, 0)
    return constants


WIRE = wire_constants()


def test_the_header_is_read_whole():
    # A header this test no longer understands must not pass by being empty.
    assert len(WIRE) >= 25, WIRE


@pytest.mark.parametrize("name", ["PROTOCOL", "PROTOCOL_MINOR", "DEFAULT_SOCKET", "SOCKET_ENV",
                                  "MAX_LINE", "HELLO_TIMEOUT_MS", "BINARY_VERSION"])
def test_scalars(name):
    assert getattr(p, name) == WIRE[name]


def test_magic_and_header():
    assert p.MAGIC == bytes([WIRE["MAGIC0"], WIRE["MAGIC1"]])
    assert p._HEADER.size == WIRE["HEADER_SIZE"]
    # The header's fields where the offsets say.
    header = p._HEADER.pack(p.MAGIC, 0x5A, 0xA5, 0x1234, 0)
    assert header[WIRE["OFFSET_MAGIC"]:WIRE["OFFSET_MAGIC"] + 2] == p.MAGIC
    assert header[WIRE["OFFSET_VERSION"]] == 0x5A
    assert header[WIRE["OFFSET_TYPE"]] == 0xA5
    assert struct.unpack_from("<H", header, WIRE["OFFSET_LENGTH"])[0] == 0x1234


RECORD_NAMES = ["ACCEL", "ACCEL_RAW", "ACCEL_TEMP", "ACCEL_RAW_TEMP",
                "ACCEL_GYRO", "ACCEL_RAW_GYRO", "ACCEL_TEMP_GYRO", "ACCEL_RAW_TEMP_GYRO",
                "ACCEL_GYRO_RAW", "ACCEL_RAW_GYRO_RAW", "ACCEL_TEMP_GYRO_RAW",
                "ACCEL_RAW_TEMP_GYRO_RAW"]


def test_record_types():
    assert sorted(p.RECORDS) == sorted(WIRE[n] for n in RECORD_NAMES)
    assert p._TYPE_TEXT == WIRE["TEXT"]


@pytest.mark.parametrize("name", RECORD_NAMES)
def test_record_sizes(name):
    assert WIRE["HEADER_SIZE"] + p.RECORDS[WIRE[name]].size == WIRE[name + "_SIZE"]


@pytest.mark.parametrize("name", RECORD_NAMES)
def test_field_offsets(name):
    """Pack a record with distinct values through the module's layout and
    read each field back at the header's offset."""
    layout = p.RECORDS[WIRE[name]]
    gyro_raw = name.endswith("_GYRO_RAW")
    gyro_name = name.removesuffix("_RAW") if gyro_raw else name  # the type it extends
    raw = "ACCEL_RAW" in name
    temp = "TEMP" in name
    values = [0x0102030405060708, -1234567890123, 1.5, -2.25, 9.75]
    if raw:
        values += [0.5, -0.75, 10.25, 1201, -1302, 16003, 0]
    gyro = "GYRO" in name
    if temp:
        values += [36.5]
    if gyro:
        values += [0.125, -0.5, 2.75]
    if gyro_raw:
        values += [0.375, -1.25, 3.5, 353, -470, 3287, 0]
    record = b"\0" * WIRE["HEADER_SIZE"] + layout.pack(*values)
    assert len(record) == WIRE[name + "_SIZE"]
    assert struct.unpack_from("<Q", record, WIRE["OFFSET_SEQ"])[0] == values[0]
    assert struct.unpack_from("<q", record, WIRE["OFFSET_T_NS"])[0] == values[1]
    assert struct.unpack_from("<3f", record, WIRE["OFFSET_XYZ"]) == (1.5, -2.25, 9.75)
    if raw:
        assert struct.unpack_from("<3f", record, WIRE["OFFSET_RAW_XYZ"]) == (0.5, -0.75, 10.25)
        assert struct.unpack_from("<3h", record, WIRE["OFFSET_COUNTS"]) == (1201, -1302, 16003)
    if temp:
        offset = WIRE["OFFSET_RAW_TEMP"] if raw else WIRE["OFFSET_TEMP"]
        assert math.isclose(struct.unpack_from("<f", record, offset)[0], 36.5)
        # Last but the gyro's parts.
        assert offset + 4 == len(record) - (12 if gyro else 0) - (20 if gyro_raw else 0)
    if gyro:
        offset = WIRE["OFFSET_" + gyro_name.replace("ACCEL", "").strip("_")]
        assert struct.unpack_from("<3f", record, offset) == (0.125, -0.5, 2.75)
        assert offset + 12 == len(record) - (20 if gyro_raw else 0)  # last but its raw part
        assert offset + 12 == WIRE[gyro_name + "_SIZE"]
    if gyro_raw:
        offset = WIRE["OFFSET_" + name.replace("ACCEL", "").strip("_")]
        assert offset == WIRE[gyro_name + "_SIZE"]  # the gyro record, then this
        assert struct.unpack_from("<3f", record, offset) == (0.375, -1.25, 3.5)
        counts = offset + WIRE["GYRO_RAW_OFFSET_COUNTS"]
        assert struct.unpack_from("<3hH", record, counts) == (353, -470, 3287, 0)
        assert counts + 8 == len(record)  # the uncorrected gyro is last
