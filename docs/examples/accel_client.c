// SPDX-License-Identifier: LGPL-2.1-or-later
/*
 * Minimal C client of accelcald's readings socket (docs/socket-protocol.md):
 * connects, checks the HELLO line, optionally asks for a lower rate, and
 * prints N corrected readings as "seq t_ns x y z" (m/s^2).
 *
 *   cc -o accel_client accel_client.c
 *   ./accel_client [-n COUNT] [-r RATE_HZ] [SOCKET]
 *
 * Each line is one JSON object; this sketch picks fields with strstr() and
 * strtod() rather than pulling in a JSON library.  strtod() follows
 * LC_NUMERIC, which stays "C" because the program never calls setlocale().
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#define LINE_MAX_BYTES 8192 /* the protocol's longest line */

struct reader {
    int fd;
    char buffer[2 * LINE_MAX_BYTES];
    size_t length;
};

/* Returns the next line (without '\n') in `line`, or -1 at EOF/error. */
static int read_line(struct reader* r, char* line, size_t size) {
    for (;;) {
        char* newline = memchr(r->buffer, '\n', r->length);
        if (newline) {
            size_t n = (size_t)(newline - r->buffer);
            if (n >= size)
                n = size - 1;
            memcpy(line, r->buffer, n);
            line[n] = '\0';
            r->length -= (size_t)(newline - r->buffer) + 1;
            memmove(r->buffer, newline + 1, r->length);
            return 0;
        }
        if (r->length == sizeof(r->buffer))
            r->length = 0; /* a line longer than the protocol allows: skip */
        ssize_t got = read(r->fd, r->buffer + r->length, sizeof(r->buffer) - r->length);
        if (got < 0 && errno == EINTR)
            continue;
        if (got <= 0)
            return -1;
        r->length += (size_t)got;
    }
}

/* The number after "key": in a JSON line, or 0 if it is missing. */
static int field(const char* line, const char* key, double* value) {
    char pattern[32];
    snprintf(pattern, sizeof(pattern), "\"%s\":", key);
    const char* at = strstr(line, pattern);
    if (!at)
        return -1;
    char* end = NULL;
    *value = strtod(at + strlen(pattern), &end);
    return end == at + strlen(pattern) ? -1 : 0;
}

int main(int argc, char** argv) {
    const char* path = "/run/accelcal/readings.sock";
    long count = 10;
    double rate = 0;
    int opt;
    while ((opt = getopt(argc, argv, "n:r:")) != -1) {
        if (opt == 'n')
            count = strtol(optarg, NULL, 10);
        else if (opt == 'r')
            rate = strtod(optarg, NULL);
        else {
            fprintf(stderr, "usage: %s [-n COUNT] [-r RATE_HZ] [SOCKET]\n", argv[0]);
            return 2;
        }
    }
    if (optind < argc)
        path = argv[optind];

    struct sockaddr_un address;
    memset(&address, 0, sizeof(address));
    address.sun_family = AF_UNIX;
    if (strlen(path) >= sizeof(address.sun_path)) {
        fprintf(stderr, "socket path too long: %s\n", path);
        return 1;
    }
    strcpy(address.sun_path, path);
    int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0 || connect(fd, (struct sockaddr*)&address, sizeof(address)) < 0) {
        fprintf(stderr, "Failed to connect to %s: %s\n", path, strerror(errno));
        return 1;
    }

    static struct reader reader;
    reader.fd = fd;
    char line[LINE_MAX_BYTES];
    double proto = 0;
    if (read_line(&reader, line, sizeof(line)) < 0 || !strstr(line, "\"class\":\"HELLO\"") ||
        field(line, "proto", &proto) < 0 || proto != 1) {
        fprintf(stderr, "Not an accelcal protocol 1 server: %s\n", line);
        return 1;
    }
    printf("%s\n", line);

    if (rate > 0) {
        char command[96];
        int n = snprintf(command, sizeof(command), "{\"cmd\":\"watch\",\"rate_hz\":%g}\n", rate);
        if (write(fd, command, (size_t)n) != n) {
            fprintf(stderr, "Failed to send the watch command: %s\n", strerror(errno));
            return 1;
        }
        /* Readings up to the WATCH reply are still at the old rate. */
        do {
            if (read_line(&reader, line, sizeof(line)) < 0) {
                fprintf(stderr, "Connection closed before the WATCH reply\n");
                return 1;
            }
        } while (!strstr(line, "\"class\":\"WATCH\""));
        fprintf(stderr, "%s\n", line);
    }

    long printed = 0;
    while (printed < count && read_line(&reader, line, sizeof(line)) == 0) {
        double seq, t_ns, x, y, z;
        if (!strstr(line, "\"class\":\"ACCEL\"")) {
            /* DROPPED, CALIBRATION, WATCH, ERROR...: show, carry on. */
            fprintf(stderr, "%s\n", line);
            continue;
        }
        if (field(line, "seq", &seq) < 0 || field(line, "t_ns", &t_ns) < 0 ||
            field(line, "x", &x) < 0 || field(line, "y", &y) < 0 || field(line, "z", &z) < 0) {
            fprintf(stderr, "Malformed reading: %s\n", line);
            return 1;
        }
        printf("%.0f %.0f %.6f %.6f %.6f\n", seq, t_ns, x, y, z);
        ++printed;
    }
    close(fd);
    return printed == count ? 0 : 1;
}
