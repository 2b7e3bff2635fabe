/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Prints COUNT readings (default 10) of the whole chip, the acceleration
 * and the angular rate of the same sample: seq t_ns x y z gx gy gz
 * (m/s^2, rad/s; the gyro's calibrated bias removed).
 *   cc -o imu_client imu_client.c $(pkg-config --cflags --libs accelcal)
 *   ./imu_client [COUNT] */
#include <accelcal/client.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>

int main(int argc, char** argv) {
    long count = argc > 1 ? atol(argv[1]) : 10;
    accelcal_client* client = accelcal_client_new(NULL); /* $ACCELCAL_SOCKET or the default */
    if (!client || accelcal_client_set_gyro(client, 1) < 0)
        return 1;
    struct accelcal_reading r;
    int result = 0;
    while (count > 0 && (result = accelcal_client_read(client, &r, -1)) > 0) {
        if (!(r.flags & ACCELCAL_READING_GYRO)) {
            /* HELLO said so: an accelerometer-only device, or a daemon
             * before protocol minor 3. */
            fprintf(stderr, "imu_client: %s has no gyroscope\n",
                    accelcal_client_get_address(client));
            accelcal_client_free(client);
            return 1;
        }
        printf("%" PRIu64 " %" PRId64 " %.6f %.6f %.6f %.6f %.6f %.6f\n", r.seq, r.t_ns, r.x, r.y,
               r.z, r.gx, r.gy, r.gz);
        count--;
    }
    if (result < 0)
        fprintf(stderr, "imu_client: %s: %s\n", accelcal_client_get_address(client),
                accelcal_strerror(result));
    accelcal_client_free(client);
    return count == 0 ? 0 : 1;
}
