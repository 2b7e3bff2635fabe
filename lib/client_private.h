/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

/*
 * libaccelcal's insides, shared by its parts (as gpsd splits libgps/):
 *   json_scan.c    a bounded reader of one flat JSON object (struct message)
 *   wire_decode.c  the protocol: messages and binary records into readings
 *                  and announcements (include/accelcal/wire.h's layout)
 *   connection.c   the socket, the epoll set, the timer, reconnection
 *   client.c       the API of include/accelcal/client.h
 * Nothing here is exported: the library is built with hidden visibility and
 * the version script (libaccelcal.sym) lists the API alone.
 */
#include <locale.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <sys/epoll.h>

#include "accelcal/client.h"

#define INPUT_CAPACITY ACCELCAL_WIRE_MAX_LINE
#define OUTPUT_CAPACITY 512
#define MAX_DEPTH 16
#define BACKOFF_FIRST_MS 100
#define BACKOFF_MAX_MS 2000

enum state {
    STATE_WAITING,    /* for the retry timer */
    STATE_CONNECTING, /* TCP connect() in progress */
    STATE_OPEN,       /* connected; `hello` says whether HELLO came */
    STATE_FATAL,      /* `fatal` says why; nothing more will happen */
};

struct accelcal_client {
    char address[256];
    bool tcp;
    char host[200];
    char port[16];

    int epoll_fd;
    int timer_fd;
    int sock;
    enum state state;
    bool hello; /* HELLO came on this connection */
    int last_error;
    int fatal;
    unsigned backoff_ms;
    bool reconnect;

    /* Settings the application asked for. */
    double rate_hz;
    bool raw;
    enum accelcal_format format;
    bool temperature;
    bool temperature_sent;
    bool gyro;
    bool gyro_sent;
    bool gyro_raw;
    bool gyro_raw_sent;
    unsigned latency_ms;
    bool latency_sent;
    bool watch_pending; /* a watch command is to be sent once the output is free */
    /* The settings of a new connection are not in force before the WATCH
     * reply: readings until then are not this client's (rate, raw). */
    bool awaiting_watch;

    /* Framing of what the server sends now: JSON lines until a WATCH reply
     * switches it. */
    enum accelcal_format framing;
    unsigned char in[INPUT_CAPACITY];
    size_t in_len;
    size_t skip;          /* bytes of an oversized binary record still to discard */
    bool discarding_line; /* an overlong line is discarded up to its newline */
    char out[OUTPUT_CAPACITY];
    size_t out_len;
    size_t out_sent;
    bool want_out; /* EPOLLOUT is requested */

    struct accelcal_info info;
    uint64_t pending_dropped;
    uint32_t pending_flags;
    locale_t c_locale;
    accelcal_message_fn message_fn; /* accelcal_client_set_message_callback() */
    void* message_data;
};

/* One message of the JSON protocol, whatever its class: the members this
 * library knows.  Everything else is skipped (the compatibility rule). */
struct message {
    char cls[16];
    uint64_t have; /* HAVE_* */
    uint64_t seq;
    int64_t t_ns;
    double xyz[3];
    double raw_xyz[3];
    double gyro_xyz[3];
    double graw_xyz[3];
    int16_t counts[3];
    int16_t gcounts[3];
    double temp_c;
    int proto;
    int proto_minor;
    char version[32];
    char device[64];
    char state[32];
    char clock[32];
    char calibration_id[128];
    char format[8];
    bool calibrated;
    bool raw;
    bool temp;
    bool temperature;
    bool gyro;      /* HELLO/WATCH "gyro": this client's setting */
    bool gyroscope; /* HELLO/DEVICE "gyroscope": the device has one */
    bool gyro_raw;  /* HELLO/WATCH "gyro_raw": this client's setting */
    double rate_hz;
    double decimation;
    double latency_ms;
    uint64_t count;
};

enum {
    HAVE_SEQ = 1u << 0,
    HAVE_T = 1u << 1,
    HAVE_X = 1u << 2,
    HAVE_Y = 1u << 3,
    HAVE_Z = 1u << 4,
    HAVE_RAW_X = 1u << 5,
    HAVE_RAW_Y = 1u << 6,
    HAVE_RAW_Z = 1u << 7,
    HAVE_COUNTS = 1u << 8,
    HAVE_TEMP_C = 1u << 9,
    HAVE_PROTO = 1u << 10,
    HAVE_PROTO_MINOR = 1u << 11,
    HAVE_VERSION = 1u << 12,
    HAVE_DEVICE = 1u << 13,
    HAVE_STATE = 1u << 14,
    HAVE_CLOCK = 1u << 15,
    HAVE_CALIBRATION_ID = 1u << 16,
    HAVE_FORMAT = 1u << 17,
    HAVE_CALIBRATED = 1u << 18,
    HAVE_RAW = 1u << 19,
    HAVE_TEMP = 1u << 20,
    HAVE_RATE = 1u << 21,
    HAVE_DECIMATION = 1u << 22,
    HAVE_LATENCY = 1u << 23,
    HAVE_COUNT = 1u << 24,
    HAVE_TEMPERATURE = 1u << 25,
    HAVE_GX = 1u << 26,
    HAVE_GY = 1u << 27,
    HAVE_GZ = 1u << 28,
    HAVE_GYRO = 1u << 29,
    HAVE_GYROSCOPE = 1u << 30,
};
/* Beyond what an enum constant (an int) holds. */
#define HAVE_GRAW_X (UINT64_C(1) << 31)
#define HAVE_GRAW_Y (UINT64_C(1) << 32)
#define HAVE_GRAW_Z (UINT64_C(1) << 33)
#define HAVE_GCOUNTS (UINT64_C(1) << 34)
#define HAVE_GYRO_RAW (UINT64_C(1) << 35)

/* ---- json_scan.c ---------------------------------------------------------- */

/* `text` (no newline) as one flat JSON object into `m`; false if it is not
 * one, or has no "class". */
bool parse_message(const char* text, size_t len, locale_t c_locale, struct message* m);

/* ---- connection.c --------------------------------------------------------- */

int64_t now_ms(void);
/* Copies `src` into `dst` of `cap` bytes, cut to fit, NUL-terminated. */
void copy_text(char* dst, size_t cap, const char* src);
/* The client's timer: the reconnection back-off, or the wait for HELLO. */
void arm_timer(accelcal_client* client, unsigned ms);
void disarm_timer(accelcal_client* client);
/* Closes the connection; with reconnection on, the timer brings the next. */
void drop_connection(accelcal_client* client, int error);
/* Closes the connection for good: `error` is what every call returns now. */
void fail_fatal(accelcal_client* client, int error);
/* Sends the application's settings as a watch command once the output is free. */
void send_watch(accelcal_client* client);
bool settings_are_default(const accelcal_client* client);
/* A new connection starts in JSON with nothing of the old one. */
void reset_input(accelcal_client* client);
void try_connect(accelcal_client* client);
/* Waits for events until `deadline` (ms of now_ms(), -1: none) and handles
 * them; 1 if any came, 0 on timeout, negative errno. */
int wait_events(accelcal_client* client, int64_t deadline);

/* ---- wire_decode.c -------------------------------------------------------- */

/* The next whole message of the input buffer: 1 for a reading (in
 * `reading`), 0 when no whole message is left, 2 after a control message. */
int next_message(accelcal_client* client, struct accelcal_reading* reading);
/* Whole messages in the buffer, up to the next reading (1) or none left (0). */
int drain(accelcal_client* client, struct accelcal_reading* reading);
/* Whole messages up to the HELLO of this connection. */
void drain_to_hello(accelcal_client* client);
