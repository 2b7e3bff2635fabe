/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * libaccelcal from a process, for the tests against accelcald:
 *   client-probe COUNT [rate=HZ] [raw] [binary] [temp] [gyro] [gyro_raw] [latency=MS]
 *   (prints a line "latency N" last: info.latency_ms)
 * prints "hello PROTO MINOR CLOCK DEVICE CALIBRATED HAS_TEMPERATURE HAS_GYRO" once connected,
 * then per reading "SEQ T_NS X Y Z RAW_X RAW_Y RAW_Z FLAGS DROPPED CONNECTIONS TEMP_C GX GY
 * GZ GRAW_X GRAW_Y GRAW_Z GCOUNT_X GCOUNT_Y GCOUNT_Z", and
 * exits 0 after COUNT readings (2 on a library error, with its text).
 * The address comes from $ACCELCAL_SOCKET.
 */
#include <accelcal/client.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int main(int argc, char** argv) {
    if (argc < 2)
        return 2;
    long count = atol(argv[1]);
    accelcal_client* client = accelcal_client_new(NULL);
    if (!client) {
        perror("accelcal_client_new");
        return 2;
    }
    for (int i = 2; i < argc; ++i) {
        if (strncmp(argv[i], "rate=", 5) == 0)
            accelcal_client_set_rate(client, atof(argv[i] + 5));
        else if (strcmp(argv[i], "raw") == 0)
            accelcal_client_set_raw(client, 1);
        else if (strcmp(argv[i], "binary") == 0)
            accelcal_client_set_format(client, ACCELCAL_FORMAT_BINARY);
        else if (strcmp(argv[i], "temp") == 0)
            accelcal_client_set_temperature(client, 1);
        else if (strcmp(argv[i], "gyro") == 0)
            accelcal_client_set_gyro(client, 1);
        else if (strcmp(argv[i], "gyro_raw") == 0)
            accelcal_client_set_gyro_raw(client, 1);
        else if (strncmp(argv[i], "latency=", 8) == 0)
            accelcal_client_set_latency(client, (unsigned)atoi(argv[i] + 8));
    }
    int r = accelcal_client_connect(client, 30000);
    if (r < 0) {
        fprintf(stderr, "connect: %s\n", strerror(-r));
        accelcal_client_free(client);
        return 2;
    }
    struct accelcal_info info;
    accelcal_client_get_info(client, &info, sizeof(info));
    printf("hello %d %d %s %s %d %d %d\n", info.proto, info.proto_minor, info.clock, info.device,
           info.calibrated, info.has_temperature, info.has_gyro);
    fflush(stdout);
    struct accelcal_reading reading;
    while (count > 0 && (r = accelcal_client_read(client, &reading, 30000)) == 1) {
        accelcal_client_get_info(client, &info, sizeof(info));
        printf("%" PRIu64 " %" PRId64 " %.6f %.6f %.6f %.6f %.6f %.6f %" PRIu32 " %" PRIu64
               " %" PRIu64 " %.3f %.6f %.6f %.6f %.9f %.9f %.9f %d %d %d\n",
               reading.seq, reading.t_ns, reading.x, reading.y, reading.z, reading.raw_x,
               reading.raw_y, reading.raw_z, reading.flags, reading.dropped, info.connections,
               reading.temp_c, reading.gx, reading.gy, reading.gz, reading.graw_x, reading.graw_y,
               reading.graw_z, reading.gcounts[0], reading.gcounts[1], reading.gcounts[2]);
        fflush(stdout);
        count--;
    }
    if (count > 0)
        fprintf(stderr, "read: %s\n", r < 0 ? strerror(-r) : "timed out");
    /* What the daemon granted, once the readings asked for came. */
    accelcal_client_get_info(client, &info, sizeof(info));
    printf("latency %d\n", info.latency_ms);
    accelcal_client_free(client);
    return count > 0 ? 2 : 0;
}
