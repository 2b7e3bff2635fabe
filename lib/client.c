/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * libaccelcal: the client side of docs/socket-protocol.md.
 *
 * Written in C so that the library needs nothing but libc at run time (no
 * libstdc++, no exceptions to keep from crossing the C ABI) and its ABI is
 * exactly what client.h says.  Everything a connection needs is inside the
 * accelcal_client allocated once by accelcal_client_new(): a fixed input
 * buffer bounds what a daemon (or anything else listening on the address)
 * can make us hold, and no reading allocates.
 *
 * The caller's fd is an epoll set holding the socket and a timerfd for the
 * reconnection back-off, so it stays the same across reconnections.
 */
#include "accelcal/client.h"

#include <errno.h>
#include <fcntl.h>
#include <locale.h>
#include <math.h>
#include <netdb.h>
#include <netinet/in.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/epoll.h>
#include <sys/socket.h>
#include <sys/timerfd.h>
#include <sys/un.h>
#include <time.h>
#include <unistd.h>

/* The server's lines are "a few hundred bytes; none exceeds 8 KiB". */
#define INPUT_CAPACITY 16384
#define OUTPUT_CAPACITY 512
#define MAX_DEPTH 16
#define BACKOFF_FIRST_MS 100
#define BACKOFF_MAX_MS 2000

#define BINARY_HEADER 8
#define BINARY_ACCEL 1
#define BINARY_ACCEL_RAW 2
#define BINARY_TEXT 3
#define BINARY_ACCEL_TEMP 4
#define BINARY_ACCEL_RAW_TEMP 5
#define BINARY_ACCEL_SIZE 36
#define BINARY_ACCEL_RAW_SIZE 56
#define BINARY_ACCEL_TEMP_SIZE 40
#define BINARY_ACCEL_RAW_TEMP_SIZE 60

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
};

/* One message of the JSON protocol, whatever its class: the members this
 * library knows.  Everything else is skipped (the compatibility rule). */
struct message {
    char cls[16];
    unsigned have;
    uint64_t seq;
    int64_t t_ns;
    double xyz[3];
    double raw_xyz[3];
    int16_t counts[3];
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
};

/* ---- JSON: a bounded reader of one flat object -------------------------- */

struct cursor {
    const char* p;
    const char* end;
    locale_t c_locale;
};

static void skip_space(struct cursor* c) {
    while (c->p < c->end && (*c->p == ' ' || *c->p == '\t' || *c->p == '\n' || *c->p == '\r'))
        c->p++;
}

static bool take(struct cursor* c, char ch) {
    skip_space(c);
    if (c->p < c->end && *c->p == ch) {
        c->p++;
        return true;
    }
    return false;
}

static int hex_digit(char ch) {
    if (ch >= '0' && ch <= '9')
        return ch - '0';
    if (ch >= 'a' && ch <= 'f')
        return ch - 'a' + 10;
    if (ch >= 'A' && ch <= 'F')
        return ch - 'A' + 10;
    return -1;
}

/* Appends one byte, keeping room for the terminator; control characters
 * become '?' so that a caller printing a device name prints no escape
 * sequence from the peer. */
static void put_byte(char* dst, size_t cap, size_t* len, unsigned char byte) {
    if (!dst || *len + 1 >= cap)
        return;
    dst[(*len)++] = (byte < 0x20 || byte == 0x7f) ? '?' : (char)byte;
}

static void put_code_point(char* dst, size_t cap, size_t* len, unsigned cp) {
    /* Only whole sequences, so truncation never splits a character. */
    unsigned char bytes[4];
    size_t n;
    if (cp < 0x80) {
        bytes[0] = (unsigned char)cp;
        n = 1;
    } else if (cp < 0x800) {
        bytes[0] = (unsigned char)(0xc0 | (cp >> 6));
        bytes[1] = (unsigned char)(0x80 | (cp & 0x3f));
        n = 2;
    } else {
        bytes[0] = (unsigned char)(0xe0 | (cp >> 12));
        bytes[1] = (unsigned char)(0x80 | ((cp >> 6) & 0x3f));
        bytes[2] = (unsigned char)(0x80 | (cp & 0x3f));
        n = 3;
    }
    if (!dst || *len + n >= cap)
        return;
    for (size_t i = 0; i < n; ++i)
        put_byte(dst, cap, len, bytes[i]);
}

/* A string at the cursor, decoded into dst (truncated to cap - 1 bytes) or
 * skipped when dst is NULL. */
static bool read_string(struct cursor* c, char* dst, size_t cap) {
    size_t len = 0;
    if (!take(c, '"'))
        return false;
    while (c->p < c->end) {
        unsigned char ch = (unsigned char)*c->p++;
        if (ch == '"') {
            if (dst && cap)
                dst[len] = '\0';
            return true;
        }
        if (ch < 0x20)
            return false;
        if (ch != '\\') {
            put_byte(dst, cap, &len, ch);
            continue;
        }
        if (c->p >= c->end)
            return false;
        ch = (unsigned char)*c->p++;
        switch (ch) {
        case '"':
        case '\\':
        case '/':
            put_byte(dst, cap, &len, ch);
            break;
        case 'b':
        case 'f':
        case 'n':
        case 'r':
        case 't':
            put_byte(dst, cap, &len, '?');
            break;
        case 'u': {
            unsigned cp = 0;
            if (c->end - c->p < 4)
                return false;
            for (int i = 0; i < 4; ++i) {
                int d = hex_digit(c->p[i]);
                if (d < 0)
                    return false;
                cp = cp << 4 | (unsigned)d;
            }
            c->p += 4;
            /* Surrogates (characters outside the BMP) are not worth a pair
             * decoder in a device name: U+FFFD. */
            put_code_point(dst, cap, &len, (cp >= 0xd800 && cp <= 0xdfff) ? 0xfffd : cp);
            break;
        }
        default:
            return false;
        }
    }
    return false;
}

/* A number: integers exactly (seq and t_ns exceed 2^53), anything else with
 * strtod in the C locale whatever the application's LC_NUMERIC. */
static bool read_number(struct cursor* c, double* value, int64_t* integer, bool* is_integer) {
    skip_space(c);
    const char* start = c->p;
    const char* p = c->p;
    bool negative = false;
    if (p < c->end && *p == '-') {
        negative = true;
        p++;
    }
    const char* digits = p;
    uint64_t magnitude = 0;
    bool overflow = false;
    while (p < c->end && *p >= '0' && *p <= '9') {
        unsigned d = (unsigned)(*p - '0');
        if (magnitude > (UINT64_MAX - d) / 10)
            overflow = true;
        else
            magnitude = magnitude * 10 + d;
        p++;
    }
    if (p == digits)
        return false;
    bool fraction = false;
    if (p < c->end && *p == '.') {
        fraction = true;
        p++;
        while (p < c->end && *p >= '0' && *p <= '9')
            p++;
    }
    if (p < c->end && (*p == 'e' || *p == 'E')) {
        fraction = true;
        p++;
        if (p < c->end && (*p == '+' || *p == '-'))
            p++;
        while (p < c->end && *p >= '0' && *p <= '9')
            p++;
    }
    c->p = p;
    *is_integer = !fraction && !overflow &&
                  (negative ? magnitude <= (uint64_t)INT64_MAX + 1 : magnitude <= UINT64_MAX);
    if (*is_integer) {
        if (negative)
            *integer = magnitude == (uint64_t)INT64_MAX + 1 ? INT64_MIN : -(int64_t)magnitude;
        else
            *integer = (int64_t)magnitude; /* seq: reinterpreted as unsigned by the caller */
        *value = negative ? -(double)magnitude : (double)magnitude;
        return true;
    }
    char text[64];
    size_t n = (size_t)(p - start);
    if (n >= sizeof(text))
        return false;
    memcpy(text, start, n);
    text[n] = '\0';
    *value = strtod_l(text, NULL, c->c_locale);
    return true;
}

static bool skip_value(struct cursor* c, int depth);

static bool skip_container(struct cursor* c, char close, bool object, int depth) {
    if (depth > MAX_DEPTH)
        return false;
    if (take(c, close))
        return true;
    for (;;) {
        if (object && (!read_string(c, NULL, 0) || !take(c, ':')))
            return false;
        if (!skip_value(c, depth + 1))
            return false;
        if (take(c, close))
            return true;
        if (!take(c, ','))
            return false;
    }
}

static bool match_word(struct cursor* c, const char* word) {
    size_t n = strlen(word);
    if ((size_t)(c->end - c->p) < n || memcmp(c->p, word, n) != 0)
        return false;
    c->p += n;
    return true;
}

static bool skip_value(struct cursor* c, int depth) {
    skip_space(c);
    if (c->p >= c->end)
        return false;
    switch (*c->p) {
    case '"':
        return read_string(c, NULL, 0);
    case '{':
        c->p++;
        return skip_container(c, '}', true, depth);
    case '[':
        c->p++;
        return skip_container(c, ']', false, depth);
    case 't':
        return match_word(c, "true");
    case 'f':
        return match_word(c, "false");
    case 'n':
        return match_word(c, "null");
    default: {
        double v;
        int64_t i;
        bool is_integer;
        return read_number(c, &v, &i, &is_integer);
    }
    }
}

static bool read_bool(struct cursor* c, bool* value) {
    skip_space(c);
    if (match_word(c, "true")) {
        *value = true;
        return true;
    }
    if (match_word(c, "false")) {
        *value = false;
        return true;
    }
    return false;
}

/* A number, or null for a value the daemon could not spell (NaN). */
static bool read_double(struct cursor* c, double* value) {
    int64_t integer;
    bool is_integer;
    skip_space(c);
    if (match_word(c, "null")) {
        *value = NAN;
        return true;
    }
    return read_number(c, value, &integer, &is_integer);
}

static bool read_integer(struct cursor* c, int64_t* integer) {
    double value;
    bool is_integer;
    return read_number(c, &value, integer, &is_integer) && is_integer;
}

/* A member's value: the ones this library knows are kept, with their type
 * checked; a known member of another type refuses the message. */
static bool read_member(struct cursor* c, const char* key, struct message* m) {
    static const char* const xyz[3] = {"x", "y", "z"};
    static const char* const raw_xyz[3] = {"raw_x", "raw_y", "raw_z"};
    int64_t integer;
    for (int axis = 0; axis < 3; ++axis) {
        if (strcmp(key, xyz[axis]) == 0) {
            m->have |= HAVE_X << axis;
            return read_double(c, &m->xyz[axis]);
        }
        if (strcmp(key, raw_xyz[axis]) == 0) {
            m->have |= HAVE_RAW_X << axis;
            return read_double(c, &m->raw_xyz[axis]);
        }
    }
    if (strcmp(key, "class") == 0)
        return read_string(c, m->cls, sizeof(m->cls));
    if (strcmp(key, "seq") == 0) {
        m->have |= HAVE_SEQ;
        if (!read_integer(c, &integer))
            return false;
        m->seq = (uint64_t)integer;
        return true;
    }
    if (strcmp(key, "t_ns") == 0) {
        m->have |= HAVE_T;
        return read_integer(c, &m->t_ns);
    }
    if (strcmp(key, "counts") == 0) {
        m->have |= HAVE_COUNTS;
        if (!take(c, '['))
            return false;
        for (int axis = 0; axis < 3; ++axis) {
            if ((axis > 0 && !take(c, ',')) || !read_integer(c, &integer) || integer < INT16_MIN ||
                integer > INT16_MAX)
                return false;
            m->counts[axis] = (int16_t)integer;
        }
        return take(c, ']');
    }
    if (strcmp(key, "temp_c") == 0) {
        m->have |= HAVE_TEMP_C;
        return read_double(c, &m->temp_c);
    }
    if (strcmp(key, "proto") == 0 || strcmp(key, "proto_minor") == 0) {
        bool minor = key[5] == '_';
        m->have |= minor ? HAVE_PROTO_MINOR : HAVE_PROTO;
        if (!read_integer(c, &integer))
            return false;
        integer = integer < 0 ? -1 : integer > 1000000 ? 1000000 : integer;
        *(minor ? &m->proto_minor : &m->proto) = (int)integer;
        return true;
    }
    struct {
        const char* key;
        unsigned bit;
        char* dst;
        size_t cap;
    } strings[] = {
        {"version", HAVE_VERSION, m->version, sizeof(m->version)},
        {"device", HAVE_DEVICE, m->device, sizeof(m->device)},
        {"state", HAVE_STATE, m->state, sizeof(m->state)},
        {"clock", HAVE_CLOCK, m->clock, sizeof(m->clock)},
        {"format", HAVE_FORMAT, m->format, sizeof(m->format)},
    };
    for (size_t i = 0; i < sizeof(strings) / sizeof(strings[0]); ++i) {
        if (strcmp(key, strings[i].key) == 0) {
            m->have |= strings[i].bit;
            return read_string(c, strings[i].dst, strings[i].cap);
        }
    }
    if (strcmp(key, "calibration_id") == 0) {
        m->have |= HAVE_CALIBRATION_ID;
        skip_space(c);
        if (match_word(c, "null")) {
            m->calibration_id[0] = '\0';
            return true;
        }
        return read_string(c, m->calibration_id, sizeof(m->calibration_id));
    }
    struct {
        const char* key;
        unsigned bit;
        bool* dst;
    } bools[] = {
        {"calibrated", HAVE_CALIBRATED, &m->calibrated},
        {"raw", HAVE_RAW, &m->raw},
        {"temp", HAVE_TEMP, &m->temp},
        {"temperature", HAVE_TEMPERATURE, &m->temperature},
    };
    for (size_t i = 0; i < sizeof(bools) / sizeof(bools[0]); ++i) {
        if (strcmp(key, bools[i].key) == 0) {
            m->have |= bools[i].bit;
            return read_bool(c, bools[i].dst);
        }
    }
    struct {
        const char* key;
        unsigned bit;
        double* dst;
    } numbers[] = {
        {"rate_hz", HAVE_RATE, &m->rate_hz},
        {"decimation", HAVE_DECIMATION, &m->decimation},
        {"latency_ms", HAVE_LATENCY, &m->latency_ms},
    };
    for (size_t i = 0; i < sizeof(numbers) / sizeof(numbers[0]); ++i) {
        if (strcmp(key, numbers[i].key) == 0) {
            m->have |= numbers[i].bit;
            return read_double(c, numbers[i].dst);
        }
    }
    if (strcmp(key, "count") == 0) {
        m->have |= HAVE_COUNT;
        if (!read_integer(c, &integer) || integer < 0)
            return false;
        m->count = (uint64_t)integer;
        return true;
    }
    /* Not ours (a newer daemon's member): skipped, whatever it holds. */
    return skip_value(c, 1);
}

static bool parse_message(const char* text, size_t len, locale_t c_locale, struct message* m) {
    struct cursor c = {text, text + len, c_locale};
    memset(m, 0, sizeof(*m));
    if (!take(&c, '{'))
        return false;
    if (!take(&c, '}')) {
        for (;;) {
            char key[32];
            if (!read_string(&c, key, sizeof(key)) || !take(&c, ':') || !read_member(&c, key, m))
                return false;
            if (take(&c, '}'))
                break;
            if (!take(&c, ','))
                return false;
        }
    }
    skip_space(&c);
    return c.p == c.end && m->cls[0] != '\0';
}

/* ---- the connection ----------------------------------------------------- */

static int64_t now_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000 + ts.tv_nsec / 1000000;
}

static void copy_text(char* dst, size_t cap, const char* src) {
    size_t n = strlen(src);
    if (n >= cap)
        n = cap - 1;
    memcpy(dst, src, n);
    dst[n] = '\0';
}

static void arm_timer(accelcal_client* client, unsigned ms) {
    struct itimerspec spec = {0};
    /* 0 would disarm the timer: 1 ns is "now". */
    spec.it_value.tv_sec = ms / 1000;
    spec.it_value.tv_nsec = ms ? (long)(ms % 1000) * 1000000 : 1;
    timerfd_settime(client->timer_fd, 0, &spec, NULL);
}

static void set_out_interest(accelcal_client* client, bool want) {
    if (client->sock < 0 || client->want_out == want)
        return;
    struct epoll_event ev = {.events = EPOLLIN | (want ? EPOLLOUT : 0), .data.fd = client->sock};
    epoll_ctl(client->epoll_fd, EPOLL_CTL_MOD, client->sock, &ev);
    client->want_out = want;
}

/* Closes the connection; with reconnection on, the timer brings the next. */
static void drop_connection(accelcal_client* client, int error) {
    if (client->sock >= 0)
        close(client->sock); /* also leaves the epoll set */
    client->sock = -1;
    client->hello = false;
    client->want_out = false;
    client->out_len = client->out_sent = 0;
    if (error)
        client->last_error = error;
    if (client->state == STATE_FATAL)
        return;
    if (!client->reconnect) {
        client->state = STATE_FATAL;
        client->fatal = error ? error : -ECONNRESET;
        return;
    }
    client->state = STATE_WAITING;
    arm_timer(client, client->backoff_ms);
    client->backoff_ms =
        client->backoff_ms * 2 > BACKOFF_MAX_MS ? BACKOFF_MAX_MS : client->backoff_ms * 2;
}

static void fail_fatal(accelcal_client* client, int error) {
    drop_connection(client, error);
    client->state = STATE_FATAL;
    client->fatal = error;
}

/* A decimal without the locale's decimal point: rates are positive and
 * below 1e9, microhertz are enough. */
static size_t format_rate(char* dst, size_t cap, double rate) {
    if (!(rate > 0) || rate > 1e9)
        rate = 0;
    unsigned long long micro = (unsigned long long)llround(rate * 1e6);
    int n = snprintf(dst, cap, "%llu.%06llu", micro / 1000000, micro % 1000000);
    return n < 0 ? 0 : (size_t)n;
}

static void send_watch(accelcal_client* client);

static void flush_output(accelcal_client* client) {
    while (client->sock >= 0 && client->out_sent < client->out_len) {
        ssize_t n = send(client->sock, client->out + client->out_sent,
                         client->out_len - client->out_sent, MSG_NOSIGNAL | MSG_DONTWAIT);
        if (n < 0) {
            if (errno == EINTR)
                continue;
            if (errno == EAGAIN || errno == EWOULDBLOCK) {
                set_out_interest(client, true);
                return;
            }
            drop_connection(client, -errno);
            return;
        }
        client->out_sent += (size_t)n;
    }
    client->out_len = client->out_sent = 0;
    set_out_interest(client, false);
    if (client->watch_pending)
        send_watch(client);
}

/* The watch command for the settings in force.  Members that an older daemon
 * does not know ("temp", "latency_ms") go out only once asked for, and it
 * ignores them (docs/socket-protocol.md, "Client commands"). */
static void send_watch(accelcal_client* client) {
    if (client->sock < 0 || !client->hello)
        return;
    if (client->out_len) {
        client->watch_pending = true;
        return;
    }
    char rate[32];
    format_rate(rate, sizeof(rate), client->rate_hz);
    int n =
        snprintf(client->out, sizeof(client->out),
                 "{\"cmd\":\"watch\",\"enable\":true,\"rate_hz\":%s,\"raw\":%s,\"format\":\"%s\"",
                 rate, client->raw ? "true" : "false",
                 client->format == ACCELCAL_FORMAT_BINARY ? "binary" : "json");
    if (client->temperature || client->temperature_sent) {
        n += snprintf(client->out + n, sizeof(client->out) - (size_t)n, ",\"temp\":%s",
                      client->temperature ? "true" : "false");
        client->temperature_sent = true;
    }
    if (client->latency_ms || client->latency_sent) {
        n += snprintf(client->out + n, sizeof(client->out) - (size_t)n, ",\"latency_ms\":%u",
                      client->latency_ms);
        client->latency_sent = true;
    }
    n += snprintf(client->out + n, sizeof(client->out) - (size_t)n, "}\n");
    client->out_len = (size_t)n;
    client->out_sent = 0;
    client->watch_pending = false;
    flush_output(client);
}

static bool settings_are_default(const accelcal_client* client) {
    return client->rate_hz == 0 && !client->raw && client->format == ACCELCAL_FORMAT_JSON &&
           !client->temperature && client->latency_ms == 0;
}

/* A new connection starts in JSON with nothing of the old one. */
static void reset_input(accelcal_client* client) {
    client->framing = ACCELCAL_FORMAT_JSON;
    client->in_len = 0;
    client->skip = 0;
    client->discarding_line = false;
    client->temperature_sent = client->latency_sent = false;
    client->awaiting_watch = false;
}

static void add_socket(accelcal_client* client, int fd, bool connecting) {
    struct epoll_event ev = {.events = EPOLLIN | (connecting ? EPOLLOUT : 0), .data.fd = fd};
    epoll_ctl(client->epoll_fd, EPOLL_CTL_ADD, fd, &ev);
    client->sock = fd;
    client->want_out = connecting;
    client->state = connecting ? STATE_CONNECTING : STATE_OPEN;
    reset_input(client);
}

static int connect_unix(accelcal_client* client) {
    struct sockaddr_un addr = {.sun_family = AF_UNIX};
    size_t len = strlen(client->address);
    if (len == 0 || len >= sizeof(addr.sun_path))
        return -ENAMETOOLONG;
    memcpy(addr.sun_path, client->address, len + 1);
    /* "@name": the abstract namespace, as systemd spells it. */
    if (addr.sun_path[0] == '@')
        addr.sun_path[0] = '\0';
    int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (fd < 0)
        return -errno;
    socklen_t size = (socklen_t)(offsetof(struct sockaddr_un, sun_path) + len + 1);
    if (connect(fd, (struct sockaddr*)&addr, size) < 0) {
        int error = -errno;
        close(fd);
        return error;
    }
    add_socket(client, fd, false);
    return 0;
}

/* getaddrinfo() blocks on a name lookup: TCP addresses are for a lab
 * network, best given as numbers. */
static int connect_tcp(accelcal_client* client) {
    struct addrinfo hints = {.ai_family = AF_UNSPEC, .ai_socktype = SOCK_STREAM};
    struct addrinfo* list = NULL;
    int r = getaddrinfo(client->host, client->port, &hints, &list);
    if (r != 0)
        return r == EAI_SYSTEM ? -errno : -EHOSTUNREACH;
    int error = -EHOSTUNREACH;
    for (struct addrinfo* ai = list; ai; ai = ai->ai_next) {
        int fd = socket(ai->ai_family, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
        if (fd < 0) {
            error = -errno;
            continue;
        }
        /* A lab network cable can go away without a FIN. */
        int on = 1;
        setsockopt(fd, SOL_SOCKET, SO_KEEPALIVE, &on, sizeof(on));
        int e = connect(fd, ai->ai_addr, ai->ai_addrlen) == 0 ? 0 : errno;
        if (e == 0 || e == EINPROGRESS) {
            add_socket(client, fd, e == EINPROGRESS);
            freeaddrinfo(list);
            return 0;
        }
        error = -e;
        close(fd);
    }
    freeaddrinfo(list);
    return error;
}

static void try_connect(accelcal_client* client) {
    if (client->state != STATE_WAITING)
        return;
    int r = client->tcp ? connect_tcp(client) : connect_unix(client);
    if (r < 0) {
        /* Not there yet (ENOENT, ECONNREFUSED), or its backlog is full
         * (EAGAIN): try again later. */
        client->state = STATE_OPEN; /* so that drop_connection() schedules */
        drop_connection(client, r);
    }
}

static void finish_connect(accelcal_client* client) {
    int error = 0;
    socklen_t len = sizeof(error);
    if (getsockopt(client->sock, SOL_SOCKET, SO_ERROR, &error, &len) < 0)
        error = errno;
    if (error) {
        drop_connection(client, -error);
        return;
    }
    client->state = STATE_OPEN;
    set_out_interest(client, false);
}

static void receive(accelcal_client* client) {
    if (client->in_len == sizeof(client->in))
        return; /* full: parsing makes room first */
    for (;;) {
        ssize_t n = recv(client->sock, client->in + client->in_len,
                         sizeof(client->in) - client->in_len, MSG_DONTWAIT);
        if (n > 0) {
            client->in_len += (size_t)n;
            return;
        }
        if (n < 0 && errno == EINTR)
            continue;
        if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK))
            return;
        /* The daemon went away (EOF) or the connection broke: what is
         * buffered is still delivered; the timer brings a new connection. */
        drop_connection(client, n == 0 ? -ECONNRESET : -errno);
        return;
    }
}

static void handle_events(accelcal_client* client, const struct epoll_event* events, int count) {
    for (int i = 0; i < count; ++i) {
        if (events[i].data.fd == client->timer_fd) {
            uint64_t expirations;
            if (read(client->timer_fd, &expirations, sizeof(expirations)) < 0 && errno != EAGAIN)
                continue;
            try_connect(client);
            continue;
        }
        if (events[i].data.fd != client->sock)
            continue; /* an event of a socket closed in this batch */
        if (client->state == STATE_CONNECTING) {
            finish_connect(client);
            continue;
        }
        if (events[i].events & EPOLLOUT)
            flush_output(client);
        if (client->sock >= 0 && (events[i].events & (EPOLLIN | EPOLLHUP | EPOLLERR)))
            receive(client);
    }
}

/* ---- messages ----------------------------------------------------------- */

static void apply_view(accelcal_client* client, const struct message* m) {
    if (m->have & HAVE_FORMAT)
        client->info.format =
            strcmp(m->format, "binary") == 0 ? ACCELCAL_FORMAT_BINARY : ACCELCAL_FORMAT_JSON;
    if (m->have & HAVE_RAW)
        client->info.raw = m->raw;
    if ((m->have & HAVE_DECIMATION) && m->decimation >= 1 && m->decimation <= 1e9)
        client->info.decimation = (unsigned)m->decimation;
    if (m->have & HAVE_TEMP)
        client->info.temperature = m->temp;
    if ((m->have & HAVE_LATENCY) && m->latency_ms >= 0 && m->latency_ms <= 1e9)
        client->info.latency_ms = (int)m->latency_ms;
    if (client->info.decimation)
        client->info.client_rate_hz = client->info.rate_hz / client->info.decimation;
}

static void apply_device(accelcal_client* client, const struct message* m) {
    if (m->have & HAVE_DEVICE)
        copy_text(client->info.device, sizeof(client->info.device), m->device);
    if (m->have & HAVE_STATE)
        copy_text(client->info.state, sizeof(client->info.state), m->state);
    if ((m->have & HAVE_RATE) && m->rate_hz >= 0 && isfinite(m->rate_hz))
        client->info.rate_hz = m->rate_hz;
    if (m->have & HAVE_TEMPERATURE)
        client->info.has_temperature = m->temperature;
}

static void apply_calibration(accelcal_client* client, const struct message* m) {
    if (m->have & HAVE_CALIBRATED)
        client->info.calibrated = m->calibrated;
    if (m->have & HAVE_CALIBRATION_ID)
        copy_text(client->info.calibration_id, sizeof(client->info.calibration_id),
                  m->calibration_id);
}

static void on_hello(accelcal_client* client, const struct message* m) {
    if (!(m->have & HAVE_PROTO) || m->proto != ACCELCAL_PROTOCOL) {
        client->info.proto = (m->have & HAVE_PROTO) ? m->proto : 0;
        fail_fatal(client, -EPROTONOSUPPORT);
        return;
    }
    bool first = !client->hello;
    client->info.proto = m->proto;
    client->info.proto_minor = (m->have & HAVE_PROTO_MINOR) ? m->proto_minor : 0;
    copy_text(client->info.version, sizeof(client->info.version),
              (m->have & HAVE_VERSION) ? m->version : "");
    copy_text(client->info.clock, sizeof(client->info.clock),
              (m->have & HAVE_CLOCK) ? m->clock : "");
    if (!(m->have & HAVE_STATE))
        client->info.state[0] = '\0';
    /* A daemon before protocol minor 2 does not say: no channel known. */
    client->info.has_temperature = 0;
    apply_device(client, m);
    apply_calibration(client, m);
    client->info.latency_ms = -1;
    client->info.temperature = 0;
    client->info.decimation = 1;
    apply_view(client, m);
    if (!first)
        return; /* the reply to a hello command */
    client->hello = true;
    client->info.connections++;
    client->pending_flags |= ACCELCAL_READING_CONNECTED;
    client->backoff_ms = BACKOFF_FIRST_MS;
    client->last_error = 0;
    if (!settings_are_default(client) || client->watch_pending) {
        client->awaiting_watch = true;
        send_watch(client);
    }
}

static void protocol_error(accelcal_client* client) {
    client->info.protocol_errors++;
}

/* Fills `reading` for an ACCEL message; false if it is not one. */
static bool on_message(accelcal_client* client, const struct message* m,
                       struct accelcal_reading* reading) {
    if (strcmp(m->cls, "ACCEL") == 0) {
        if (client->awaiting_watch)
            return false;
        const unsigned needed = HAVE_SEQ | HAVE_T | HAVE_X | HAVE_Y | HAVE_Z;
        if ((m->have & needed) != needed) {
            protocol_error(client);
            return false;
        }
        memset(reading, 0, sizeof(*reading));
        reading->seq = m->seq;
        reading->t_ns = m->t_ns;
        reading->x = m->xyz[0];
        reading->y = m->xyz[1];
        reading->z = m->xyz[2];
        reading->raw_x = reading->raw_y = reading->raw_z = NAN;
        reading->temp_c = NAN;
        const unsigned raw = HAVE_RAW_X | HAVE_RAW_Y | HAVE_RAW_Z;
        if ((m->have & raw) == raw) {
            reading->raw_x = m->raw_xyz[0];
            reading->raw_y = m->raw_xyz[1];
            reading->raw_z = m->raw_xyz[2];
            if (m->have & HAVE_COUNTS)
                memcpy(reading->counts, m->counts, sizeof(reading->counts));
            reading->flags |= ACCELCAL_READING_RAW;
        }
        if ((m->have & HAVE_TEMP_C) && isfinite(m->temp_c)) {
            reading->temp_c = m->temp_c;
            reading->flags |= ACCELCAL_READING_TEMPERATURE;
        }
        return true;
    }
    if (strcmp(m->cls, "HELLO") == 0) {
        on_hello(client, m);
    } else if (strcmp(m->cls, "WATCH") == 0) {
        apply_view(client, m);
        client->awaiting_watch = false;
        /* The WATCH reply is the last message in the old format. */
        if (m->have & HAVE_FORMAT)
            client->framing = (enum accelcal_format)client->info.format;
    } else if (strcmp(m->cls, "DROPPED") == 0) {
        client->pending_dropped += m->count;
        client->info.dropped += m->count;
    } else if (strcmp(m->cls, "CALIBRATION") == 0) {
        apply_calibration(client, m);
        client->pending_flags |= ACCELCAL_READING_INFO_CHANGED;
    } else if (strcmp(m->cls, "DEVICE") == 0) {
        apply_device(client, m);
        if (client->info.decimation)
            client->info.client_rate_hz = client->info.rate_hz / client->info.decimation;
        client->pending_flags |= ACCELCAL_READING_INFO_CHANGED;
    }
    /* PONG, ERROR and classes of newer daemons: nothing to do. */
    return false;
}

static bool on_text(accelcal_client* client, const char* text, size_t len,
                    struct accelcal_reading* reading) {
    struct message m;
    if (!parse_message(text, len, client->c_locale, &m)) {
        protocol_error(client);
        return false;
    }
    return on_message(client, &m, reading);
}

static uint64_t le64(const unsigned char* p) {
    uint64_t v = 0;
    for (int i = 7; i >= 0; --i)
        v = v << 8 | p[i];
    return v;
}

static float lef32(const unsigned char* p) {
    uint32_t bits =
        (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
    float f;
    memcpy(&f, &bits, sizeof(f));
    return f;
}

static bool on_binary_accel(const unsigned char* rec, unsigned type,
                            struct accelcal_reading* reading) {
    memset(reading, 0, sizeof(*reading));
    reading->seq = le64(rec + 8);
    reading->t_ns = (int64_t)le64(rec + 16);
    reading->x = lef32(rec + 24);
    reading->y = lef32(rec + 28);
    reading->z = lef32(rec + 32);
    reading->raw_x = reading->raw_y = reading->raw_z = NAN;
    reading->temp_c = NAN;
    if (type == BINARY_ACCEL_TEMP || type == BINARY_ACCEL_RAW_TEMP) {
        /* Last in the record (offset 36 or 56); NaN: the device has none. */
        float temp = lef32(rec + (type == BINARY_ACCEL_TEMP ? 36 : 56));
        if (isfinite(temp)) {
            reading->temp_c = temp;
            reading->flags |= ACCELCAL_READING_TEMPERATURE;
        }
    }
    if (type == BINARY_ACCEL_RAW || type == BINARY_ACCEL_RAW_TEMP) {
        reading->raw_x = lef32(rec + 36);
        reading->raw_y = lef32(rec + 40);
        reading->raw_z = lef32(rec + 44);
        for (int axis = 0; axis < 3; ++axis)
            reading->counts[axis] =
                (int16_t)(uint16_t)(rec[48 + 2 * axis] | rec[49 + 2 * axis] << 8);
        reading->flags |= ACCELCAL_READING_RAW;
    }
    return true;
}

/*
 * Takes the next whole message out of the input buffer.  Returns 1 for a
 * reading (in `reading`), 0 when no whole message is left, 2 after a control
 * message.
 */
static int next_message(accelcal_client* client, struct accelcal_reading* reading) {
    unsigned char* in = client->in;
    size_t used = 0;
    int result = 0;

    if (client->skip) {
        used = client->skip < client->in_len ? client->skip : client->in_len;
        client->skip -= used;
        result = used ? 2 : 0;
    } else if (client->framing == ACCELCAL_FORMAT_JSON) {
        unsigned char* nl = memchr(in, '\n', client->in_len);
        if (!nl) {
            if (client->in_len == sizeof(client->in)) {
                /* A line longer than any the protocol has: not ours to
                 * hold.  Its bytes go, up to its newline. */
                if (!client->discarding_line)
                    protocol_error(client);
                client->discarding_line = true;
                used = client->in_len;
                result = 2;
            }
        } else {
            size_t len = (size_t)(nl - in);
            used = len + 1;
            result = 2;
            if (client->discarding_line) {
                client->discarding_line = false;
            } else {
                while (len && in[len - 1] == '\r')
                    len--;
                if (len && on_text(client, (const char*)in, len, reading))
                    result = 1;
            }
        }
    } else if (client->in_len >= BINARY_HEADER) {
        unsigned type = in[3];
        size_t length = (size_t)in[4] | (size_t)in[5] << 8;
        if (in[0] != 'A' || in[1] != 'C' || in[2] != 1 || length < BINARY_HEADER ||
            (type == BINARY_ACCEL && length < BINARY_ACCEL_SIZE) ||
            (type == BINARY_ACCEL_RAW && length < BINARY_ACCEL_RAW_SIZE) ||
            (type == BINARY_ACCEL_TEMP && length < BINARY_ACCEL_TEMP_SIZE) ||
            (type == BINARY_ACCEL_RAW_TEMP && length < BINARY_ACCEL_RAW_TEMP_SIZE)) {
            /* Lost framing: nothing after this can be trusted. */
            protocol_error(client);
            client->in_len = 0;
            drop_connection(client, -EPROTO);
            return 0;
        }
        if (length > sizeof(client->in)) {
            if (type == BINARY_TEXT)
                protocol_error(client);
            client->skip = length;
            return 2;
        }
        if (client->in_len < length)
            return 0;
        used = length;
        result = 2;
        if ((type == BINARY_ACCEL || type == BINARY_ACCEL_RAW || type == BINARY_ACCEL_TEMP ||
             type == BINARY_ACCEL_RAW_TEMP) &&
            !client->awaiting_watch) {
            on_binary_accel(in, type, reading);
            result = 1;
        } else if (type == BINARY_TEXT) {
            if (on_text(client, (const char*)in + BINARY_HEADER, length - BINARY_HEADER, reading))
                result = 1;
        }
        /* Other types: a newer daemon's, skipped by their length. */
    }
    if (used) {
        /* A connection dropped by a message (a bad HELLO) has emptied the
         * buffer already. */
        if (used > client->in_len)
            used = client->in_len;
        memmove(in, in + used, client->in_len - used);
        client->in_len -= used;
    }
    if (result == 1) {
        reading->dropped = client->pending_dropped;
        reading->flags |= client->pending_flags;
        client->pending_dropped = 0;
        client->pending_flags = 0;
    }
    return result;
}

/* Whole messages in the buffer, up to the next reading. */
static int drain(accelcal_client* client, struct accelcal_reading* reading) {
    for (;;) {
        int r = next_message(client, reading);
        if (r != 2)
            return r;
    }
}

/* Whole messages up to the HELLO of this connection, which comes first;
 * readings before it break the protocol and are not delivered. */
static void drain_to_hello(accelcal_client* client) {
    struct accelcal_reading scratch;
    while (!client->hello && next_message(client, &scratch) != 0) {
    }
}

/* Waits for events and handles them; false on timeout. */
static int wait_events(accelcal_client* client, int64_t deadline) {
    struct epoll_event events[4];
    int timeout = -1;
    if (deadline >= 0) {
        int64_t left = deadline - now_ms();
        timeout = left <= 0 ? 0 : left > 1000000000 ? 1000000000 : (int)left;
    }
    int n = epoll_wait(client->epoll_fd, events, 4, timeout);
    if (n < 0)
        return errno == EINTR ? 1 : -errno;
    handle_events(client, events, n);
    return n > 0;
}

/* ---- the API ------------------------------------------------------------ */

static int parse_address(accelcal_client* client, const char* address) {
    if (strlen(address) >= sizeof(client->address))
        return -ENAMETOOLONG;
    copy_text(client->address, sizeof(client->address), address);
    if (strncmp(address, "tcp:", 4) != 0)
        return 0;
    /* tcp:HOST:PORT, tcp:[V6]:PORT */
    const char* host = address + 4;
    const char* colon = strrchr(host, ':');
    if (!colon || colon == host || !colon[1] || strlen(colon + 1) >= sizeof(client->port))
        return -EINVAL;
    size_t host_len = (size_t)(colon - host);
    if (host[0] == '[' && host_len >= 2 && host[host_len - 1] == ']') {
        host++;
        host_len -= 2;
    }
    if (host_len == 0 || host_len >= sizeof(client->host))
        return -EINVAL;
    memcpy(client->host, host, host_len);
    client->host[host_len] = '\0';
    copy_text(client->port, sizeof(client->port), colon + 1);
    client->tcp = true;
    return 0;
}

ACCELCAL_EXPORT accelcal_client* accelcal_client_new(const char* address) {
    if (!address) {
        address = getenv("ACCELCAL_SOCKET");
        if (!address || !*address)
            address = ACCELCAL_DEFAULT_SOCKET;
    }
    accelcal_client* client = calloc(1, sizeof(*client));
    if (!client)
        return NULL;
    client->sock = client->epoll_fd = client->timer_fd = -1;
    int r = parse_address(client, address);
    if (r < 0) {
        free(client);
        errno = -r;
        return NULL;
    }
    client->c_locale = newlocale(LC_ALL_MASK, "C", (locale_t)0);
    client->epoll_fd = epoll_create1(EPOLL_CLOEXEC);
    client->timer_fd = timerfd_create(CLOCK_MONOTONIC, TFD_NONBLOCK | TFD_CLOEXEC);
    if (!client->c_locale || client->epoll_fd < 0 || client->timer_fd < 0) {
        int error = errno ? errno : ENOMEM;
        accelcal_client_free(client);
        errno = error;
        return NULL;
    }
    struct epoll_event ev = {.events = EPOLLIN, .data.fd = client->timer_fd};
    epoll_ctl(client->epoll_fd, EPOLL_CTL_ADD, client->timer_fd, &ev);
    client->reconnect = true;
    client->backoff_ms = BACKOFF_FIRST_MS;
    client->info.latency_ms = -1;
    client->info.decimation = 1;
    /* The first connection attempt is the timer's first expiry: so the
     * caller's fd is readable at once, and connecting happens inside a
     * read as every reconnection does. */
    client->state = STATE_WAITING;
    arm_timer(client, 0);
    return client;
}

ACCELCAL_EXPORT void accelcal_client_free(accelcal_client* client) {
    if (!client)
        return;
    if (client->sock >= 0)
        close(client->sock);
    if (client->timer_fd >= 0)
        close(client->timer_fd);
    if (client->epoll_fd >= 0)
        close(client->epoll_fd);
    if (client->c_locale)
        freelocale(client->c_locale);
    free(client);
}

static int settings_changed(accelcal_client* client) {
    send_watch(client);
    return 0;
}

ACCELCAL_EXPORT int accelcal_client_set_rate(accelcal_client* client, double rate_hz) {
    if (!client || !(rate_hz >= 0) || rate_hz > 1e9)
        return -EINVAL;
    client->rate_hz = rate_hz;
    return settings_changed(client);
}

ACCELCAL_EXPORT int accelcal_client_set_raw(accelcal_client* client, int enable) {
    if (!client)
        return -EINVAL;
    client->raw = enable != 0;
    return settings_changed(client);
}

ACCELCAL_EXPORT int accelcal_client_set_format(accelcal_client* client,
                                               enum accelcal_format format) {
    if (!client || (format != ACCELCAL_FORMAT_JSON && format != ACCELCAL_FORMAT_BINARY))
        return -EINVAL;
    client->format = format;
    return settings_changed(client);
}

ACCELCAL_EXPORT int accelcal_client_set_temperature(accelcal_client* client, int enable) {
    if (!client)
        return -EINVAL;
    client->temperature = enable != 0;
    return settings_changed(client);
}

ACCELCAL_EXPORT int accelcal_client_set_latency(accelcal_client* client, unsigned ms) {
    if (!client || ms > 60000)
        return -EINVAL;
    client->latency_ms = ms;
    return settings_changed(client);
}

ACCELCAL_EXPORT int accelcal_client_set_reconnect(accelcal_client* client, int enable) {
    if (!client)
        return -EINVAL;
    client->reconnect = enable != 0;
    return 0;
}

static int64_t deadline_of(int timeout_ms) {
    return timeout_ms < 0 ? -1 : now_ms() + timeout_ms;
}

ACCELCAL_EXPORT int accelcal_client_connect(accelcal_client* client, int timeout_ms) {
    if (!client)
        return -EINVAL;
    int64_t deadline = deadline_of(timeout_ms);
    for (;;) {
        drain_to_hello(client);
        if (client->state == STATE_FATAL)
            return client->fatal;
        if (client->hello)
            return 0;
        int r = wait_events(client, deadline);
        if (r < 0)
            return r;
        /* Whatever came: a peer that keeps sending but never a HELLO does
         * not keep us past the deadline. */
        if (deadline >= 0 && now_ms() >= deadline) {
            drain_to_hello(client);
            if (client->hello)
                return 0;
            return client->last_error ? client->last_error : -ETIMEDOUT;
        }
    }
}

ACCELCAL_EXPORT int accelcal_client_read(accelcal_client* client, struct accelcal_reading* reading,
                                         int timeout_ms) {
    if (!client || !reading)
        return -EINVAL;
    int64_t deadline = deadline_of(timeout_ms);
    for (;;) {
        if (drain(client, reading) == 1)
            return 1;
        if (client->state == STATE_FATAL)
            return client->fatal;
        if (client->sock < 0)
            client->in_len = 0; /* the tail of a connection that is gone */
        int r = wait_events(client, deadline);
        if (r < 0)
            return r;
        if (deadline >= 0 && now_ms() >= deadline)
            return drain(client, reading) == 1 ? 1 : 0;
    }
}

ACCELCAL_EXPORT int accelcal_client_get_fd(const accelcal_client* client) {
    return client ? client->epoll_fd : -EINVAL;
}

ACCELCAL_EXPORT int accelcal_client_get_info(const accelcal_client* client,
                                             struct accelcal_info* info, size_t size) {
    if (!client || !info)
        return -EINVAL;
    /* A caller built against an older, shorter struct gets its part. */
    memcpy(info, &client->info, size < sizeof(client->info) ? size : sizeof(client->info));
    return 0;
}

ACCELCAL_EXPORT int accelcal_client_is_connected(const accelcal_client* client) {
    return client && client->sock >= 0 && client->hello;
}

ACCELCAL_EXPORT const char* accelcal_client_get_address(const accelcal_client* client) {
    return client ? client->address : NULL;
}

/*
 * For tests/fuzz only (hidden, and local in the version script): `data` as
 * the bytes a peer sent over successive connections, through the same
 * parser, without a socket.  The first byte chooses the settings, so that
 * both the default and the negotiating paths are reached.
 */
int accelcal_fuzz_feed(const uint8_t* data, size_t size);
int accelcal_fuzz_feed(const uint8_t* data, size_t size) {
    accelcal_client* client = calloc(1, sizeof(*client));
    if (!client || size == 0) {
        free(client);
        return 0;
    }
    client->sock = client->epoll_fd = client->timer_fd = -1;
    client->c_locale = newlocale(LC_ALL_MASK, "C", (locale_t)0);
    client->reconnect = true;
    client->backoff_ms = BACKOFF_FIRST_MS;
    client->info.decimation = 1;
    client->raw = data[0] & 1;
    client->format = (data[0] & 2) ? ACCELCAL_FORMAT_BINARY : ACCELCAL_FORMAT_JSON;
    client->rate_hz = (data[0] & 4) ? 10 : 0;
    client->state = STATE_OPEN;
    size_t at = 1;
    while (client->c_locale && at < size && client->state != STATE_FATAL) {
        if (client->state != STATE_OPEN) {
            /* Dropped (lost framing): the next bytes are a new connection. */
            client->state = STATE_OPEN;
            reset_input(client);
        }
        size_t room = sizeof(client->in) - client->in_len;
        size_t n = size - at < room ? size - at : room;
        memcpy(client->in + client->in_len, data + at, n);
        client->in_len += n;
        at += n;
        struct accelcal_reading reading;
        while (drain(client, &reading) == 1) {
        }
    }
    accelcal_client_free(client);
    return 0;
}
