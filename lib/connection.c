/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * libaccelcal: the connection.  The caller's fd is an epoll set holding the
 * socket and a timerfd (the reconnection back-off, or the bound on the wait
 * for HELLO), so it stays the same across reconnections.
 */
#include <errno.h>
#include <math.h>
#include <netdb.h>
#include <netinet/in.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/timerfd.h>
#include <sys/un.h>
#include <time.h>
#include <unistd.h>

#include "client_private.h"

int64_t now_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000 + ts.tv_nsec / 1000000;
}

void copy_text(char* dst, size_t cap, const char* src) {
    size_t n = strlen(src);
    if (n >= cap)
        n = cap - 1;
    memcpy(dst, src, n);
    dst[n] = '\0';
}

void arm_timer(accelcal_client* client, unsigned ms) {
    struct itimerspec spec = {0};
    /* 0 would disarm the timer: 1 ns is "now". */
    spec.it_value.tv_sec = ms / 1000;
    spec.it_value.tv_nsec = ms ? (long)(ms % 1000) * 1000000 : 1;
    timerfd_settime(client->timer_fd, 0, &spec, NULL);
}

void disarm_timer(accelcal_client* client) {
    struct itimerspec spec = {0};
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
void drop_connection(accelcal_client* client, int error) {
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

void fail_fatal(accelcal_client* client, int error) {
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
 * does not know ("temp", "gyro", "gyro_raw", "latency_ms") go out only once asked for, and it
 * ignores them (docs/socket-protocol.md, "Client commands"). */
void send_watch(accelcal_client* client) {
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
    if (client->gyro || client->gyro_sent) {
        n += snprintf(client->out + n, sizeof(client->out) - (size_t)n, ",\"gyro\":%s",
                      client->gyro ? "true" : "false");
        client->gyro_sent = true;
    }
    if (client->gyro_raw || client->gyro_raw_sent) {
        n += snprintf(client->out + n, sizeof(client->out) - (size_t)n, ",\"gyro_raw\":%s",
                      client->gyro_raw ? "true" : "false");
        client->gyro_raw_sent = true;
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

bool settings_are_default(const accelcal_client* client) {
    return client->rate_hz == 0 && !client->raw && client->format == ACCELCAL_FORMAT_JSON &&
           !client->temperature && !client->gyro && !client->gyro_raw && client->latency_ms == 0;
}

/* A new connection starts in JSON with nothing of the old one. */
void reset_input(accelcal_client* client) {
    client->framing = ACCELCAL_FORMAT_JSON;
    client->in_len = 0;
    client->skip = 0;
    client->discarding_line = false;
    client->temperature_sent = client->latency_sent = client->gyro_sent = false;
    client->gyro_raw_sent = false;
    client->awaiting_watch = false;
}

static void add_socket(accelcal_client* client, int fd, bool connecting) {
    struct epoll_event ev = {.events = EPOLLIN | (connecting ? EPOLLOUT : 0), .data.fd = fd};
    epoll_ctl(client->epoll_fd, EPOLL_CTL_ADD, fd, &ev);
    client->sock = fd;
    client->want_out = connecting;
    client->state = connecting ? STATE_CONNECTING : STATE_OPEN;
    reset_input(client);
    /* The timer, idle while a connection is up, bounds the wait for HELLO. */
    if (!connecting)
        arm_timer(client, ACCELCAL_WIRE_HELLO_TIMEOUT_MS);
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

void try_connect(accelcal_client* client) {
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
    arm_timer(client, ACCELCAL_WIRE_HELLO_TIMEOUT_MS);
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
            if (client->state == STATE_OPEN && !client->hello) {
                /* Connected, and no greeting in time: not accelcald. */
                fail_fatal(client, -EPROTO);
                continue;
            }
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

/* Waits for events and handles them; false on timeout. */
int wait_events(accelcal_client* client, int64_t deadline) {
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
