/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * libaccelcal: the protocol of docs/socket-protocol.md, decoded.  JSON lines
 * and binary records (include/accelcal/wire.h) become readings, and the
 * daemon's announcements (HELLO, WATCH, CALIBRATION, DEVICE, DROPPED) the
 * client's info.  A peer that does not greet with HELLO first is refused.
 */
#include <errno.h>
#include <math.h>
#include <string.h>

#include "client_private.h"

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
    if (m->have & HAVE_GYRO)
        client->info.gyro = m->gyro;
    if (m->have & HAVE_GYRO_RAW)
        client->info.gyro_raw = m->gyro_raw;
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
    if (m->have & HAVE_GYROSCOPE)
        client->info.has_gyro = m->gyroscope;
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
    client->info.has_gyro = 0; /* likewise before protocol minor 3 */
    apply_device(client, m);
    apply_calibration(client, m);
    client->info.latency_ms = -1;
    client->info.temperature = 0;
    client->info.gyro = 0;
    client->info.gyro_raw = 0;
    client->info.decimation = 1;
    apply_view(client, m);
    if (!first)
        return; /* the reply to a hello command */
    client->hello = true;
    disarm_timer(client);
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

/* Three rates into x, y, z when the message has all three and they are
 * numbers (null or NaN: the device has no gyro), else NaN; true when set. */
static bool set_rates(double* x, double* y, double* z, bool have, const double rates[3]) {
    *x = *y = *z = NAN;
    if (!have || !isfinite(rates[0]) || !isfinite(rates[1]) || !isfinite(rates[2]))
        return false;
    *x = rates[0];
    *y = rates[1];
    *z = rates[2];
    return true;
}

static void set_gyro(struct accelcal_reading* reading, bool have, const double gyro[3]) {
    if (set_rates(&reading->gx, &reading->gy, &reading->gz, have, gyro))
        reading->flags |= ACCELCAL_READING_GYRO;
}

/* graw_x/y/z and gcounts, the gyro uncorrected. */
static void set_gyro_raw(struct accelcal_reading* reading, bool have, const double graw[3],
                         const int16_t gcounts[3]) {
    if (!set_rates(&reading->graw_x, &reading->graw_y, &reading->graw_z, have, graw))
        return;
    memcpy(reading->gcounts, gcounts, sizeof(reading->gcounts));
    reading->flags |= ACCELCAL_READING_GYRO_RAW;
}

/* Fills `reading` for an ACCEL message; false if it is not one. */
static bool on_message(accelcal_client* client, const struct message* m,
                       struct accelcal_reading* reading) {
    if (client->state == STATE_FATAL)
        return false; /* what is left of a connection already refused */
    if (!client->hello && strcmp(m->cls, "HELLO") != 0) {
        /* accelcald greets first: a peer that does not is something else
         * (a wrong path, another service), and none of it is a reading. */
        fail_fatal(client, -EPROTO);
        return false;
    }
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
        const unsigned gyro = HAVE_GX | HAVE_GY | HAVE_GZ;
        set_gyro(reading, (m->have & gyro) == gyro, m->gyro_xyz);
        const uint64_t gyro_raw = HAVE_GRAW_X | HAVE_GRAW_Y | HAVE_GRAW_Z | HAVE_GCOUNTS;
        set_gyro_raw(reading, (m->have & gyro_raw) == gyro_raw, m->graw_xyz, m->gcounts);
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
        if (!client->hello && client->state != STATE_FATAL)
            fail_fatal(client, -EPROTO); /* its first line is not ours */
        return false;
    }
    const bool is_reading = on_message(client, &m, reading);
    /* Passed on once accepted: nothing of a peer that is not accelcald. */
    if (client->message_fn && client->hello && client->state != STATE_FATAL)
        client->message_fn(text, len, client->message_data);
    return is_reading;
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

static void le16_counts(const unsigned char* p, int16_t counts[3]) {
    for (int axis = 0; axis < 3; ++axis)
        counts[axis] = (int16_t)(uint16_t)(p[2 * axis] | p[2 * axis + 1] << 8);
}

/* What a reading record holds: the type of 1, 2, 4, 5 it extends and what is
 * appended to that: types 6-9 f32 gx, gy, gz, types 10-13 those and the
 * gyro uncorrected (wire.h). */
struct record_parts {
    unsigned base;
    bool gyro;
    bool gyro_raw;
};

static struct record_parts parts_of(unsigned type) {
    static const struct {
        unsigned type;
        struct record_parts parts;
    } extended[] = {
        {ACCELCAL_WIRE_ACCEL_GYRO, {ACCELCAL_WIRE_ACCEL, true, false}},
        {ACCELCAL_WIRE_ACCEL_RAW_GYRO, {ACCELCAL_WIRE_ACCEL_RAW, true, false}},
        {ACCELCAL_WIRE_ACCEL_TEMP_GYRO, {ACCELCAL_WIRE_ACCEL_TEMP, true, false}},
        {ACCELCAL_WIRE_ACCEL_RAW_TEMP_GYRO, {ACCELCAL_WIRE_ACCEL_RAW_TEMP, true, false}},
        {ACCELCAL_WIRE_ACCEL_GYRO_RAW, {ACCELCAL_WIRE_ACCEL, true, true}},
        {ACCELCAL_WIRE_ACCEL_RAW_GYRO_RAW, {ACCELCAL_WIRE_ACCEL_RAW, true, true}},
        {ACCELCAL_WIRE_ACCEL_TEMP_GYRO_RAW, {ACCELCAL_WIRE_ACCEL_TEMP, true, true}},
        {ACCELCAL_WIRE_ACCEL_RAW_TEMP_GYRO_RAW, {ACCELCAL_WIRE_ACCEL_RAW_TEMP, true, true}},
    };
    for (size_t i = 0; i < sizeof(extended) / sizeof(extended[0]); ++i)
        if (extended[i].type == type)
            return extended[i].parts;
    return (struct record_parts){type, false, false};
}

/* The size of an ACCEL record of `type` (types 1, 2, 4-13); 0 for other types. */
static size_t accel_size(unsigned type) {
    const struct record_parts parts = parts_of(type);
    size_t size = 0;
    switch (parts.base) {
    case ACCELCAL_WIRE_ACCEL:
        size = ACCELCAL_WIRE_ACCEL_SIZE;
        break;
    case ACCELCAL_WIRE_ACCEL_RAW:
        size = ACCELCAL_WIRE_ACCEL_RAW_SIZE;
        break;
    case ACCELCAL_WIRE_ACCEL_TEMP:
        size = ACCELCAL_WIRE_ACCEL_TEMP_SIZE;
        break;
    case ACCELCAL_WIRE_ACCEL_RAW_TEMP:
        size = ACCELCAL_WIRE_ACCEL_RAW_TEMP_SIZE;
        break;
    default:
        return 0;
    }
    return size + (parts.gyro ? ACCELCAL_WIRE_GYRO_SIZE : 0) +
           (parts.gyro_raw ? ACCELCAL_WIRE_GYRO_RAW_SIZE : 0);
}

static bool on_binary_accel(const unsigned char* rec, unsigned record_type,
                            struct accelcal_reading* reading) {
    const struct record_parts parts = parts_of(record_type);
    const unsigned type = parts.base;
    memset(reading, 0, sizeof(*reading));
    reading->seq = le64(rec + ACCELCAL_WIRE_OFFSET_SEQ);
    reading->t_ns = (int64_t)le64(rec + ACCELCAL_WIRE_OFFSET_T_NS);
    reading->x = lef32(rec + ACCELCAL_WIRE_OFFSET_XYZ);
    reading->y = lef32(rec + ACCELCAL_WIRE_OFFSET_XYZ + 4);
    reading->z = lef32(rec + ACCELCAL_WIRE_OFFSET_XYZ + 8);
    reading->raw_x = reading->raw_y = reading->raw_z = NAN;
    reading->temp_c = NAN;
    if (type == ACCELCAL_WIRE_ACCEL_TEMP || type == ACCELCAL_WIRE_ACCEL_RAW_TEMP) {
        /* Last in the record (offset 36 or 56); NaN: the device has none. */
        float temp =
            lef32(rec + (type == ACCELCAL_WIRE_ACCEL_TEMP ? ACCELCAL_WIRE_OFFSET_TEMP
                                                          : ACCELCAL_WIRE_OFFSET_RAW_TEMP));
        if (isfinite(temp)) {
            reading->temp_c = temp;
            reading->flags |= ACCELCAL_READING_TEMPERATURE;
        }
    }
    if (type == ACCELCAL_WIRE_ACCEL_RAW || type == ACCELCAL_WIRE_ACCEL_RAW_TEMP) {
        reading->raw_x = lef32(rec + ACCELCAL_WIRE_OFFSET_RAW_XYZ);
        reading->raw_y = lef32(rec + ACCELCAL_WIRE_OFFSET_RAW_XYZ + 4);
        reading->raw_z = lef32(rec + ACCELCAL_WIRE_OFFSET_RAW_XYZ + 8);
        le16_counts(rec + ACCELCAL_WIRE_OFFSET_COUNTS, reading->counts);
        reading->flags |= ACCELCAL_READING_RAW;
    }
    reading->gx = reading->gy = reading->gz = NAN;
    reading->graw_x = reading->graw_y = reading->graw_z = NAN;
    if (parts.gyro) {
        /* At the size of the record without it (wire.h, OFFSET_*GYRO). */
        const unsigned char* at = rec + accel_size(type);
        const double gyro[3] = {lef32(at), lef32(at + 4), lef32(at + 8)};
        set_gyro(reading, true, gyro);
    }
    if (parts.gyro_raw) {
        /* At the size of the gyro record (wire.h, OFFSET_*GYRO_RAW). */
        const unsigned char* at = rec + accel_size(type) + ACCELCAL_WIRE_GYRO_SIZE;
        const double graw[3] = {lef32(at), lef32(at + 4), lef32(at + 8)};
        int16_t gcounts[3];
        le16_counts(at + ACCELCAL_WIRE_GYRO_RAW_OFFSET_COUNTS, gcounts);
        set_gyro_raw(reading, true, graw, gcounts);
    }
    return true;
}

/*
 * Takes the next whole message out of the input buffer.  Returns 1 for a
 * reading (in `reading`), 0 when no whole message is left, 2 after a control
 * message.
 */
int next_message(accelcal_client* client, struct accelcal_reading* reading) {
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
                if (!client->hello && client->state != STATE_FATAL)
                    fail_fatal(client, -EPROTO); /* no greeting is this long */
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
    } else if (client->in_len >= ACCELCAL_WIRE_HEADER_SIZE) {
        unsigned type = in[ACCELCAL_WIRE_OFFSET_TYPE];
        size_t length = (size_t)in[ACCELCAL_WIRE_OFFSET_LENGTH] |
                        (size_t)in[ACCELCAL_WIRE_OFFSET_LENGTH + 1] << 8;
        if (in[0] != ACCELCAL_WIRE_MAGIC0 || in[1] != ACCELCAL_WIRE_MAGIC1 ||
            in[ACCELCAL_WIRE_OFFSET_VERSION] != ACCELCAL_WIRE_BINARY_VERSION ||
            length < ACCELCAL_WIRE_HEADER_SIZE || length < accel_size(type)) {
            /* Lost framing: nothing after this can be trusted. */
            protocol_error(client);
            client->in_len = 0;
            drop_connection(client, -EPROTO);
            return 0;
        }
        if (length > sizeof(client->in)) {
            if (type == ACCELCAL_WIRE_TEXT)
                protocol_error(client);
            client->skip = length;
            return 2;
        }
        if (client->in_len < length)
            return 0;
        used = length;
        result = 2;
        if (accel_size(type) && !client->awaiting_watch) {
            on_binary_accel(in, type, reading);
            result = 1;
        } else if (type == ACCELCAL_WIRE_TEXT) {
            if (on_text(client, (const char*)in + ACCELCAL_WIRE_HEADER_SIZE,
                        length - ACCELCAL_WIRE_HEADER_SIZE, reading))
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
int drain(accelcal_client* client, struct accelcal_reading* reading) {
    for (;;) {
        int r = next_message(client, reading);
        if (r != 2)
            return r;
    }
}

/* Whole messages up to the HELLO of this connection, which comes first;
 * readings before it break the protocol and are not delivered. */
void drain_to_hello(accelcal_client* client) {
    struct accelcal_reading scratch;
    while (!client->hello && next_message(client, &scratch) != 0) {
    }
}
