/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

/*
 * The readings socket's wire format, defined once (docs/socket-protocol.md
 * says what each part means).  accelcald's encoder (daemon/stream/protocol.*)
 * and libaccelcal's decoder (lib/) take every number here from this file;
 * the Python module (python/accelcal/_protocol.py) is checked against it by
 * a test that reads this header (tests/client/test_wire_header.py), so a
 * change that misses one side fails.  Plain C and preprocessor constants
 * only: C, C++ and that test read it alike.  Installed with
 * libaccelcal-dev as <accelcal/wire.h>.
 */

/* ---- versions -------------------------------------------------------- */

/* HELLO "proto": a client refuses a daemon of another major version. */
#define ACCELCAL_WIRE_PROTOCOL 1
/*
 * HELLO "proto_minor": compatible additions within the major version.
 * 1: HELLO names the clock of t_ns and carries this number.
 * 2: the die temperature ("temp" in watch, "temp_c" in ACCEL, HELLO and
 *    DEVICE "temperature", binary ACCEL_TEMP and ACCEL_RAW_TEMP).
 * 3: the gyroscope ("gyro" in watch, "gx", "gy", "gz" in ACCEL, rad/s;
 *    HELLO and DEVICE "gyroscope"; binary ACCEL_GYRO ... ACCEL_RAW_TEMP_GYRO).
 * 4: the gyro uncorrected ("gyro_raw" in watch, "graw_x", "graw_y",
 *    "graw_z" and "gcounts" in ACCEL; binary ACCEL_GYRO_RAW ...
 *    ACCEL_RAW_TEMP_GYRO_RAW).
 */
#define ACCELCAL_WIRE_PROTOCOL_MINOR 4

/* ---- where --------------------------------------------------------------- */

#define ACCELCAL_WIRE_DEFAULT_SOCKET "/run/accelcal/readings.sock"
/* The environment variable that overrides the default socket in clients. */
#define ACCELCAL_WIRE_SOCKET_ENV "ACCELCAL_SOCKET"

/* ---- the JSON protocol ------------------------------------------------ */

/*
 * The longest line a client holds.  The daemon's lines are a few hundred
 * bytes and none exceeds 8 KiB; a longer one is not the daemon's and is
 * discarded up to its newline.
 */
#define ACCELCAL_WIRE_MAX_LINE 16384
/*
 * The daemon sends HELLO first, as soon as it accepts a connection.  A peer
 * that sends anything else first, or nothing within this time, is not
 * accelcald (a wrong path, another service) and clients give up on it.  The
 * margin covers a daemon started by socket activation on a slow board.
 */
#define ACCELCAL_WIRE_HELLO_TIMEOUT_MS 5000

/* ---- binary records ----------------------------------------------------- */

/*
 * All little-endian.  Every record starts with the same 8-byte header, so a
 * reader can always find the next one and skip types it does not know:
 *   0  u8[2] magic 'A' 'C'      4  u16 length of the whole record, bytes
 *   2  u8    version (1)        6  u16 reserved, 0
 *   3  u8    type
 */
#define ACCELCAL_WIRE_MAGIC0 'A'
#define ACCELCAL_WIRE_MAGIC1 'C'
#define ACCELCAL_WIRE_BINARY_VERSION 1
#define ACCELCAL_WIRE_HEADER_SIZE 8

#define ACCELCAL_WIRE_OFFSET_MAGIC 0
#define ACCELCAL_WIRE_OFFSET_VERSION 2
#define ACCELCAL_WIRE_OFFSET_TYPE 3
#define ACCELCAL_WIRE_OFFSET_LENGTH 4

/* Record types (header byte 3). */
/* + u64 seq, i64 t_ns, f32 x, y, z (corrected) */
#define ACCELCAL_WIRE_ACCEL 1
/* ACCEL + f32 raw_x, raw_y, raw_z, i16 counts x, y, z, u16 pad 0 */
#define ACCELCAL_WIRE_ACCEL_RAW 2
/* + the UTF-8 text of one JSON object of the JSON protocol, no newline */
#define ACCELCAL_WIRE_TEXT 3
/* ACCEL + f32 temp_c (NaN: the device has none) */
#define ACCELCAL_WIRE_ACCEL_TEMP 4
/* ACCEL_RAW + f32 temp_c */
#define ACCELCAL_WIRE_ACCEL_RAW_TEMP 5
/*
 * Each of the four above + f32 gx, gy, gz (rad/s; NaN: the device has no
 * gyro), at the end: the record without the gyro, then 12 bytes.
 */
#define ACCELCAL_WIRE_ACCEL_GYRO 6
#define ACCELCAL_WIRE_ACCEL_RAW_GYRO 7
#define ACCELCAL_WIRE_ACCEL_TEMP_GYRO 8
#define ACCELCAL_WIRE_ACCEL_RAW_TEMP_GYRO 9
/*
 * Each of the four gyro types above + the gyro uncorrected, at the end, laid
 * out as ACCEL_RAW's part after ACCEL: f32 graw_x, graw_y, graw_z (rad/s,
 * counts x in_anglvel_scale, nothing subtracted; NaN: the device has no
 * gyro), i16 gcounts x, y, z (0 without a gyro), u16 pad 0.  The record of
 * the gyro type, then 20 bytes; gx, gy, gz stay where that type has them.
 */
#define ACCELCAL_WIRE_ACCEL_GYRO_RAW 10
#define ACCELCAL_WIRE_ACCEL_RAW_GYRO_RAW 11
#define ACCELCAL_WIRE_ACCEL_TEMP_GYRO_RAW 12
#define ACCELCAL_WIRE_ACCEL_RAW_TEMP_GYRO_RAW 13

/* Sizes of whole records, header included. */
#define ACCELCAL_WIRE_ACCEL_SIZE 36
#define ACCELCAL_WIRE_ACCEL_RAW_SIZE 56
#define ACCELCAL_WIRE_ACCEL_TEMP_SIZE 40
#define ACCELCAL_WIRE_ACCEL_RAW_TEMP_SIZE 60
#define ACCELCAL_WIRE_GYRO_SIZE 12 /* what the gyro adds to a record */
#define ACCELCAL_WIRE_ACCEL_GYRO_SIZE 48
#define ACCELCAL_WIRE_ACCEL_RAW_GYRO_SIZE 68
#define ACCELCAL_WIRE_ACCEL_TEMP_GYRO_SIZE 52
#define ACCELCAL_WIRE_ACCEL_RAW_TEMP_GYRO_SIZE 72
#define ACCELCAL_WIRE_GYRO_RAW_SIZE 20 /* what the uncorrected gyro adds to a gyro record */
#define ACCELCAL_WIRE_ACCEL_GYRO_RAW_SIZE 68
#define ACCELCAL_WIRE_ACCEL_RAW_GYRO_RAW_SIZE 88
#define ACCELCAL_WIRE_ACCEL_TEMP_GYRO_RAW_SIZE 72
#define ACCELCAL_WIRE_ACCEL_RAW_TEMP_GYRO_RAW_SIZE 92

/* Field offsets from the start of a record. */
#define ACCELCAL_WIRE_OFFSET_SEQ 8       /* u64 */
#define ACCELCAL_WIRE_OFFSET_T_NS 16     /* i64 */
#define ACCELCAL_WIRE_OFFSET_XYZ 24      /* f32[3], corrected */
#define ACCELCAL_WIRE_OFFSET_RAW_XYZ 36  /* f32[3], ACCEL_RAW and ACCEL_RAW_TEMP */
#define ACCELCAL_WIRE_OFFSET_COUNTS 48   /* i16[3], ACCEL_RAW and ACCEL_RAW_TEMP */
#define ACCELCAL_WIRE_OFFSET_TEMP 36     /* f32, ACCEL_TEMP */
#define ACCELCAL_WIRE_OFFSET_RAW_TEMP 56 /* f32, ACCEL_RAW_TEMP */
/* f32[3] gx, gy, gz: at the size of the record without the gyro. */
#define ACCELCAL_WIRE_OFFSET_GYRO 36          /* ACCEL_GYRO */
#define ACCELCAL_WIRE_OFFSET_RAW_GYRO 56      /* ACCEL_RAW_GYRO */
#define ACCELCAL_WIRE_OFFSET_TEMP_GYRO 40     /* ACCEL_TEMP_GYRO */
#define ACCELCAL_WIRE_OFFSET_RAW_TEMP_GYRO 60 /* ACCEL_RAW_TEMP_GYRO */
/* f32[3] graw_x, graw_y, graw_z: at the size of the gyro record it extends. */
#define ACCELCAL_WIRE_OFFSET_GYRO_RAW 48          /* ACCEL_GYRO_RAW */
#define ACCELCAL_WIRE_OFFSET_RAW_GYRO_RAW 68      /* ACCEL_RAW_GYRO_RAW */
#define ACCELCAL_WIRE_OFFSET_TEMP_GYRO_RAW 52     /* ACCEL_TEMP_GYRO_RAW */
#define ACCELCAL_WIRE_OFFSET_RAW_TEMP_GYRO_RAW 72 /* ACCEL_RAW_TEMP_GYRO_RAW */
/* i16[3] gcounts x, y, z: this far after graw_x (as counts after raw_x). */
#define ACCELCAL_WIRE_GYRO_RAW_OFFSET_COUNTS 12
