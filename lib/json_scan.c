/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * libaccelcal: a bounded reader of one flat JSON object, the daemon's lines.
 * Only the members struct message knows are kept; everything else is
 * skipped (the protocol's compatibility rule), nesting to MAX_DEPTH.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "client_private.h"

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

/* [int16, int16, int16]: the chip's registers (counts, gcounts). */
static bool read_counts(struct cursor* c, int16_t counts[3]) {
    int64_t integer;
    if (!take(c, '['))
        return false;
    for (int axis = 0; axis < 3; ++axis) {
        if ((axis > 0 && !take(c, ',')) || !read_integer(c, &integer) || integer < INT16_MIN ||
            integer > INT16_MAX)
            return false;
        counts[axis] = (int16_t)integer;
    }
    return take(c, ']');
}

/* A member's value: the ones this library knows are kept, with their type
 * checked; a known member of another type refuses the message. */
static bool read_member(struct cursor* c, const char* key, struct message* m) {
    static const char* const xyz[3] = {"x", "y", "z"};
    static const char* const raw_xyz[3] = {"raw_x", "raw_y", "raw_z"};
    static const char* const gyro_xyz[3] = {"gx", "gy", "gz"};
    static const char* const graw_xyz[3] = {"graw_x", "graw_y", "graw_z"};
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
        if (strcmp(key, gyro_xyz[axis]) == 0) { /* null: the device has no gyro */
            m->have |= HAVE_GX << axis;
            return read_double(c, &m->gyro_xyz[axis]);
        }
        if (strcmp(key, graw_xyz[axis]) == 0) { /* null likewise */
            m->have |= HAVE_GRAW_X << axis;
            return read_double(c, &m->graw_xyz[axis]);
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
        return read_counts(c, m->counts);
    }
    if (strcmp(key, "gcounts") == 0) {
        skip_space(c);
        if (match_word(c, "null"))
            return true; /* the device has no gyro */
        m->have |= HAVE_GCOUNTS;
        return read_counts(c, m->gcounts);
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
    /* The members that are a boolean (flag) or a number, and where each goes. */
    struct {
        const char* key;
        uint64_t bit;
        bool* flag;
        double* number;
    } fields[] = {
        {"calibrated", HAVE_CALIBRATED, &m->calibrated, NULL},
        {"raw", HAVE_RAW, &m->raw, NULL},
        {"temp", HAVE_TEMP, &m->temp, NULL},
        {"temperature", HAVE_TEMPERATURE, &m->temperature, NULL},
        {"gyro", HAVE_GYRO, &m->gyro, NULL},
        {"gyroscope", HAVE_GYROSCOPE, &m->gyroscope, NULL},
        {"gyro_raw", HAVE_GYRO_RAW, &m->gyro_raw, NULL},
        {"rate_hz", HAVE_RATE, NULL, &m->rate_hz},
        {"decimation", HAVE_DECIMATION, NULL, &m->decimation},
        {"latency_ms", HAVE_LATENCY, NULL, &m->latency_ms},
    };
    for (size_t i = 0; i < sizeof(fields) / sizeof(fields[0]); ++i) {
        if (strcmp(key, fields[i].key) == 0) {
            m->have |= fields[i].bit;
            return fields[i].flag ? read_bool(c, fields[i].flag) : read_double(c, fields[i].number);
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

bool parse_message(const char* text, size_t len, locale_t c_locale, struct message* m) {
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
