/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

/*
 * libaccelcal: a client of accelcald's readings socket (docs/socket-protocol.md).
 *
 *     accelcal_client *c = accelcal_client_new(NULL);
 *     struct accelcal_reading r;
 *     while (accelcal_client_read(c, &r, -1) > 0)
 *         printf("%" PRIu64 " %f %f %f\n", r.seq, r.x, r.y, r.z);
 *     accelcal_client_free(c);
 *
 * A client is one connection that reconnects by itself when the daemon
 * restarts.  It allocates only in accelcal_client_new(); reading never
 * allocates.  One client must not be used by two threads at once; different
 * clients are independent.  Functions that can fail return a negative errno
 * value (accelcal_client_new() returns NULL and sets errno).  See
 * libaccelcal(3).
 */

#include <accelcal/wire.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#if defined(__GNUC__) && defined(ACCELCAL_BUILDING_LIBRARY)
#define ACCELCAL_EXPORT __attribute__((visibility("default")))
#else
#define ACCELCAL_EXPORT
#endif

/* The protocol version this library speaks (HELLO "proto"). */
#define ACCELCAL_PROTOCOL ACCELCAL_WIRE_PROTOCOL
/* The default socket; $ACCELCAL_SOCKET overrides it. */
#define ACCELCAL_DEFAULT_SOCKET ACCELCAL_WIRE_DEFAULT_SOCKET

typedef struct accelcal_client accelcal_client;

enum accelcal_format {
    ACCELCAL_FORMAT_JSON = 0,   /* newline-delimited JSON (the default) */
    ACCELCAL_FORMAT_BINARY = 1, /* fixed binary records, for high rates */
};

/* accelcal_reading.flags */
enum {
    /* raw_x/raw_y/raw_z and counts are set (accelcal_client_set_raw()). */
    ACCELCAL_READING_RAW = 1u << 0,
    /* temp_c is set (the daemon sent a temperature). */
    ACCELCAL_READING_TEMPERATURE = 1u << 1,
    /* The first reading of a new connection: the daemon (re)started or the
     * client reconnected; accelcal_client_get_info() has its new HELLO. */
    ACCELCAL_READING_CONNECTED = 1u << 2,
    /* The calibration, the device or its state changed since the previous
     * reading (CALIBRATION or DEVICE message); see accelcal_client_get_info(). */
    ACCELCAL_READING_INFO_CHANGED = 1u << 3,
    /* gx/gy/gz are set (accelcal_client_set_gyro(), a device with a gyro). */
    ACCELCAL_READING_GYRO = 1u << 4,
    /* graw_x/graw_y/graw_z and gcounts are set (accelcal_client_set_gyro_raw(),
     * a device with a gyro).  Since 0.3. */
    ACCELCAL_READING_GYRO_RAW = 1u << 5,
};

struct accelcal_reading {
    uint64_t seq;   /* +1 per sensor sample; a gap means samples lost before the socket */
    int64_t t_ns;   /* the sample's time, ns, on the clock HELLO names (info.clock) */
    double x, y, z; /* corrected specific force A = S (V - O), m/s^2 */
    double raw_x, raw_y, raw_z; /* V = counts x scale, m/s^2; NaN unless ACCELCAL_READING_RAW */
    double temp_c;     /* chip temperature, degrees C; NaN unless ACCELCAL_READING_TEMPERATURE */
    int16_t counts[3]; /* the chip's registers; 0 unless ACCELCAL_READING_RAW */
    uint16_t reserved0;
    uint32_t flags;   /* ACCELCAL_READING_* */
    uint64_t dropped; /* readings the daemon dropped for this client just before this one */
    /* Angular rate about x, y, z, rad/s, the calibrated bias removed; NaN
     * unless ACCELCAL_READING_GYRO.  Same sample (seq, t_ns) as x/y/z.
     * Since 0.2, in what was reserved. */
    double gx, gy, gz;
    /* The gyro's registers; 0 unless ACCELCAL_READING_GYRO_RAW.  Since 0.3,
     * in what was reserved. */
    int16_t gcounts[3];
    uint16_t reserved1;
    /* The same angular rate uncorrected: gcounts x in_anglvel_scale, rad/s,
     * nothing subtracted (what a fit of the gyro's bias needs); NaN unless
     * ACCELCAL_READING_GYRO_RAW.  Since 0.3, appended: programs built
     * against 0.2 call the accelcal_client_read() of LIBACCELCAL_0, which
     * fills their shorter struct only. */
    double graw_x, graw_y, graw_z;
};

/* What the daemon announced (HELLO, then CALIBRATION, DEVICE and WATCH). */
struct accelcal_info {
    int proto;                /* HELLO "proto" (1) */
    int proto_minor;          /* HELLO "proto_minor"; 0 from daemons older than it */
    char version[32];         /* accelcald's version */
    char device[64];          /* IIO device name; "" before a device was found */
    char state[32];           /* "streaming", "no-device", "error", ...; "" if not announced */
    char clock[32];           /* clock of t_ns ("realtime"); "" if not announced */
    char calibration_id[128]; /* "" when not calibrated */
    int calibrated;           /* x/y/z are corrected by a stored calibration */
    int format;               /* enum accelcal_format in force */
    int raw;                  /* raw values on */
    int temperature;          /* temperature granted */
    int latency_ms;           /* latency granted, ms; -1 if the daemon did not say */
    unsigned decimation;      /* every n-th sensor reading is delivered */
    double rate_hz;           /* the sensor's rate */
    double client_rate_hz;    /* the rate this client gets */
    uint64_t connections;     /* HELLOs seen: 1 on the first connection, +1 per reconnection */
    uint64_t dropped;         /* readings dropped for this client, all connections together */
    uint64_t protocol_errors; /* lines or records from the daemon that were refused */
    /* The device has a die temperature channel (HELLO and DEVICE
     * "temperature"): accelcal_client_set_temperature() then gives temp_c.
     * 0 where the daemon does not say (before protocol minor 2).  Last, so
     * that a caller built against an older header (a smaller `size`) gets
     * what it knows. */
    int has_temperature;
    /* The device has a gyro that accelcald reads (HELLO and DEVICE
     * "gyroscope", protocol minor 3; 0 before), and whether this client gets
     * it (HELLO and WATCH "gyro").  Since 0.2. */
    int has_gyro;
    int gyro;
    /* Whether this client gets the gyro uncorrected (HELLO and WATCH
     * "gyro_raw", protocol minor 4; 0 before).  Since 0.3. */
    int gyro_raw;
};

/*
 * A client of the socket at `address`: a path, or "tcp:HOST:PORT" (a lab
 * network, docs/socket-protocol.md); NULL means $ACCELCAL_SOCKET when it is
 * set, else ACCELCAL_DEFAULT_SOCKET.  Does not connect yet: the first read
 * or accelcal_client_connect() does.  NULL with errno on failure.
 */
ACCELCAL_EXPORT accelcal_client* accelcal_client_new(const char* address);
ACCELCAL_EXPORT void accelcal_client_free(accelcal_client* client);

/*
 * Settings, sent to the daemon on every (re)connection and at once when
 * connected.  The daemon's WATCH reply says what it granted
 * (accelcal_client_get_info()).
 */
/* Readings per second for this client (decimated by the daemon); 0: every reading. */
ACCELCAL_EXPORT int accelcal_client_set_rate(accelcal_client* client, double rate_hz);
/* Uncorrected values and counts as well. */
ACCELCAL_EXPORT int accelcal_client_set_raw(accelcal_client* client, int enable);
ACCELCAL_EXPORT int accelcal_client_set_format(accelcal_client* client,
                                               enum accelcal_format format);
/* Asks for temp_c in readings; daemons that do not offer it ignore the request. */
ACCELCAL_EXPORT int accelcal_client_set_temperature(accelcal_client* client, int enable);
/* Asks for gx/gy/gz in readings (protocol minor 3); daemons that do not
 * offer it ignore the request.  Since 0.2. */
ACCELCAL_EXPORT int accelcal_client_set_gyro(accelcal_client* client, int enable);
/* Asks for the gyro uncorrected as well, graw_x/graw_y/graw_z and gcounts
 * (protocol minor 4); it brings gx/gy/gz with it.  Daemons that do not offer
 * it ignore the request.  Since 0.3. */
ACCELCAL_EXPORT int accelcal_client_set_gyro_raw(accelcal_client* client, int enable);
/* Asks for at most `ms` of latency (batching); 0 withdraws the request.
 * Daemons that do not offer it ignore it. */
ACCELCAL_EXPORT int accelcal_client_set_latency(accelcal_client* client, unsigned ms);
/* Reconnect after the connection is lost (default on): 0.1 s, doubling to 2 s. */
ACCELCAL_EXPORT int accelcal_client_set_reconnect(accelcal_client* client, int enable);

/*
 * Calls `fn` with the text of every JSON message the daemon sends (a line,
 * without its newline, or a binary Text record), as it came, once the
 * library has taken it in: for a program that logs or relays the stream
 * verbatim.  Binary ACCEL records are not text and do not come here.  `fn`
 * runs inside accelcal_client_read() and accelcal_client_connect(), and
 * must not call the client.  NULL removes it.  Since 0.1.2.
 */
typedef void (*accelcal_message_fn)(const char* json, size_t length, void* userdata);
ACCELCAL_EXPORT int accelcal_client_set_message_callback(accelcal_client* client,
                                                         accelcal_message_fn fn, void* userdata);

/*
 * Waits up to `timeout_ms` (-1: for ever) until connected and HELLO is in.
 * 0, or -ETIMEDOUT, or the connection's error (-ENOENT, -ECONNREFUSED,
 * -EACCES, -EPROTONOSUPPORT for a protocol version this library does not know,
 * -EPROTO for a peer that is not accelcald; accelcal_strerror() says each).
 */
ACCELCAL_EXPORT int accelcal_client_connect(accelcal_client* client, int timeout_ms);

/*
 * The next reading, waiting up to `timeout_ms` (0: do not wait, -1: for
 * ever).  1: `reading` is filled in; 0: none within the timeout; negative
 * errno on an error that reconnecting does not cure (-EPROTONOSUPPORT, -EPROTO,
 * and with reconnection off, -ECONNRESET once the connection is gone).
 * Versioned: since 0.3 it fills the struct with graw_x ... at its end
 * (LIBACCELCAL_0.3); programs linked before get the 0.2 struct filled.
 */
ACCELCAL_EXPORT int accelcal_client_read(accelcal_client* client, struct accelcal_reading* reading,
                                         int timeout_ms);

/*
 * A file descriptor for the caller's poll()/epoll loop: readable when
 * accelcal_client_read(client, &r, 0) has something to do.  It stays the same
 * across reconnections.  When it is readable, call accelcal_client_read()
 * with timeout 0 until it returns 0.
 */
ACCELCAL_EXPORT int accelcal_client_get_fd(const accelcal_client* client);

/* Copies the daemon's announcements into `info` (`size` = sizeof(*info)). */
ACCELCAL_EXPORT int accelcal_client_get_info(const accelcal_client* client,
                                             struct accelcal_info* info, size_t size);
/* 1 while connected and HELLO is in, else 0. */
ACCELCAL_EXPORT int accelcal_client_is_connected(const accelcal_client* client);
/* The address in use (path or tcp:HOST:PORT). */
ACCELCAL_EXPORT const char* accelcal_client_get_address(const accelcal_client* client);

/*
 * One line for a person about an error these functions returned (a negative
 * errno value): what it means for a client of accelcald and what to do.
 * -EPROTO means the peer is not accelcald: it sent something else than HELLO
 * first, or nothing within ACCELCAL_WIRE_HELLO_TIMEOUT_MS.  The string is
 * static; never NULL.  Since 0.2.
 */
ACCELCAL_EXPORT const char* accelcal_strerror(int error);

#ifdef __cplusplus
}
#endif
