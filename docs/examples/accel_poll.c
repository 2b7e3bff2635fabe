/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* libaccelcal in the caller's own poll() loop, next to its other fds: prints
 * COUNT readings (default 10) and a line per calibration change or
 * reconnection.
 *   cc -o accel_poll accel_poll.c $(pkg-config --cflags --libs accelcal) */
#include <accelcal/client.h>
#include <inttypes.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>

int main(int argc, char** argv) {
    long count = argc > 1 ? atol(argv[1]) : 10;
    accelcal_client* client = accelcal_client_new(NULL);
    if (!client)
        return 1;
    struct pollfd fds[1] = {{.fd = accelcal_client_get_fd(client), .events = POLLIN}};
    while (count > 0 && poll(fds, 1, -1) > 0) {
        struct accelcal_reading r;
        int result = 0;
        /* Readable: read without waiting until nothing is left. */
        while (count > 0 && (result = accelcal_client_read(client, &r, 0)) > 0) {
            if (r.flags & (ACCELCAL_READING_CONNECTED | ACCELCAL_READING_INFO_CHANGED)) {
                struct accelcal_info info;
                accelcal_client_get_info(client, &info, sizeof(info));
                printf("# %s, %s, calibrated %d, t_ns on %s\n", info.device, info.state,
                       info.calibrated, info.clock);
            }
            if (r.dropped)
                printf("# %" PRIu64 " dropped\n", r.dropped);
            printf("%" PRIu64 " %" PRId64 " %.6f %.6f %.6f\n", r.seq, r.t_ns, r.x, r.y, r.z);
            count--;
        }
        if (count > 0 && result < 0) {
            fprintf(stderr, "accel_poll: %s: %s\n", accelcal_client_get_address(client),
                    accelcal_strerror(result));
            break;
        }
    }
    accelcal_client_free(client);
    return count == 0 ? 0 : 1;
}
