/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * libaccelcal: the client side of docs/socket-protocol.md, its API
 * (include/accelcal/client.h).
 *
 * Written in C so that the library needs nothing but libc at run time (no
 * libstdc++, no exceptions to keep from crossing the C ABI) and its ABI is
 * exactly what client.h says.  Everything a connection needs is inside the
 * accelcal_client allocated once by accelcal_client_new(): a fixed input
 * buffer bounds what a daemon (or anything else listening on the address)
 * can make us hold, and no reading allocates.  client_private.h says which
 * file holds which part.
 */
#include <errno.h>
#include <locale.h>
#include <stdlib.h>
#include <string.h>
#include <sys/epoll.h>
#include <sys/timerfd.h>
#include <unistd.h>

#include "client_private.h"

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
        address = getenv(ACCELCAL_WIRE_SOCKET_ENV);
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

/* The switches a client asks for (raw, temperature, gyro): one of `client`'s. */
static int set_switch(accelcal_client* client, bool* field, int enable) {
    *field = enable != 0;
    return settings_changed(client);
}

ACCELCAL_EXPORT int accelcal_client_set_raw(accelcal_client* client, int enable) {
    return client ? set_switch(client, &client->raw, enable) : -EINVAL;
}

ACCELCAL_EXPORT int accelcal_client_set_format(accelcal_client* client,
                                               enum accelcal_format format) {
    if (!client || (format != ACCELCAL_FORMAT_JSON && format != ACCELCAL_FORMAT_BINARY))
        return -EINVAL;
    client->format = format;
    return settings_changed(client);
}

ACCELCAL_EXPORT int accelcal_client_set_temperature(accelcal_client* client, int enable) {
    return client ? set_switch(client, &client->temperature, enable) : -EINVAL;
}

ACCELCAL_EXPORT int accelcal_client_set_gyro(accelcal_client* client, int enable) {
    return client ? set_switch(client, &client->gyro, enable) : -EINVAL;
}

ACCELCAL_EXPORT int accelcal_client_set_gyro_raw(accelcal_client* client, int enable) {
    return client ? set_switch(client, &client->gyro_raw, enable) : -EINVAL;
}

ACCELCAL_EXPORT int accelcal_client_set_latency(accelcal_client* client, unsigned ms) {
    if (!client || ms > 60000)
        return -EINVAL;
    client->latency_ms = ms;
    return settings_changed(client);
}

ACCELCAL_EXPORT int accelcal_client_set_message_callback(accelcal_client* client,
                                                         accelcal_message_fn fn, void* userdata) {
    if (!client)
        return -EINVAL;
    client->message_fn = fn;
    client->message_data = userdata;
    return 0;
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

static int read_reading(accelcal_client* client, struct accelcal_reading* reading, int timeout_ms) {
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

/*
 * accelcal_client_read() has two versions since 0.3, as glibc versions a
 * function whose struct grew: struct accelcal_reading gained graw_x ... at
 * its end, and a program built against 0.1 or 0.2 passes the shorter struct
 * it knows.  Programs linked from 0.3 on get accelcal_client_read@@
 * LIBACCELCAL_0.3 (the default: also what a static link of these objects
 * resolves accelcal_client_read to); those linked before keep calling
 * accelcal_client_read@LIBACCELCAL_0, which writes nothing past their
 * struct.  Neither internal name is exported (libaccelcal.sym).
 */
ACCELCAL_EXPORT int accelcal_client_read_0_3(accelcal_client* client,
                                             struct accelcal_reading* reading, int timeout_ms);
ACCELCAL_EXPORT int accelcal_client_read_0_3(accelcal_client* client,
                                             struct accelcal_reading* reading, int timeout_ms) {
    return read_reading(client, reading, timeout_ms);
}
__asm__(".symver accelcal_client_read_0_3, accelcal_client_read@@LIBACCELCAL_0.3");

/* The struct of 0.2 ends where graw_x begins; what it has is at the same
 * offsets in the whole one it is copied from. */
#define READING_SIZE_BEFORE_0_3 offsetof(struct accelcal_reading, graw_x)
_Static_assert(offsetof(struct accelcal_reading, gcounts) ==
                   offsetof(struct accelcal_reading, gz) + sizeof(double),
               "gcounts is where 0.2 had its reserved[1], graw_x where its struct ended");
ACCELCAL_EXPORT int accelcal_client_read_before_0_3(accelcal_client* client, void* reading,
                                                    int timeout_ms);
ACCELCAL_EXPORT int accelcal_client_read_before_0_3(accelcal_client* client, void* reading,
                                                    int timeout_ms) {
    if (!reading)
        return -EINVAL;
    struct accelcal_reading whole;
    const int r = read_reading(client, &whole, timeout_ms);
    if (r == 1)
        memcpy(reading, &whole, READING_SIZE_BEFORE_0_3);
    return r;
}
__asm__(".symver accelcal_client_read_before_0_3, accelcal_client_read@LIBACCELCAL_0");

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

ACCELCAL_EXPORT const char* accelcal_strerror(int error) {
    switch (error) {
    case -EPROTO:
        return "the peer is not accelcald: it did not greet with HELLO (a wrong socket path, or "
               "another service on it?)";
    case -EPROTONOSUPPORT:
        return "accelcald speaks a protocol version this library does not know: update "
               "libaccelcal";
    case -ETIMEDOUT:
        return "accelcald did not answer in time";
    case -ENOENT:
    case -ECONNREFUSED:
        return "accelcald is not running (no readings socket): 'systemctl status accelcald'";
    case -EACCES:
    case -EPERM:
        return "permission denied on the readings socket: readings are for group 'accelcal' "
               "('sudo adduser $USER accelcal', then log in again)";
    default:
        return strerror(error < 0 ? -error : error);
    }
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
