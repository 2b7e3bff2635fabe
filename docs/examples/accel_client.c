/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Prints COUNT readings (default 10) at RATE_HZ (default: the sensor's rate):
 *   cc -o accel_client accel_client.c $(pkg-config --cflags --libs accelcal)
 *   ./accel_client [COUNT [RATE_HZ]] */
#include <accelcal/client.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>

int main(int argc, char** argv) {
    long count = argc > 1 ? atol(argv[1]) : 10;
    accelcal_client* client = accelcal_client_new(NULL); /* $ACCELCAL_SOCKET or the default */
    if (!client || (argc > 2 && accelcal_client_set_rate(client, atof(argv[2])) < 0))
        return 1;
    struct accelcal_reading r;
    int result = 0;
    while (count > 0 && (result = accelcal_client_read(client, &r, -1)) > 0) {
        printf("%" PRIu64 " %" PRId64 " %.6f %.6f %.6f\n", r.seq, r.t_ns, r.x, r.y, r.z);
        count--;
    }
    if (result < 0)
        fprintf(stderr, "accel_client: %s: %s\n", accelcal_client_get_address(client),
                accelcal_strerror(result));
    accelcal_client_free(client);
    return count == 0 ? 0 : 1;
}
