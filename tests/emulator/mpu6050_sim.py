# SPDX-License-Identifier: LGPL-2.1-or-later
"""The simulated MPU6050 behind the emulated sysfs tree.

It models a real, imperfect sensor: a true sensitivity matrix S and offset O
within the datasheet, white noise of 400 ug/sqrt(Hz) over the low-pass
bandwidth the driver picks, int16 quantisation and the rails.  The inverse
model is what the calibration recovers:

    V = S^-1 A + O        (A: specific force, V: raw reading, both m/s^2)
    counts = round(V / scale + noise + offset registers), clipped to int16

O is the offset with the accelerometer offset registers at their factory
trim; what in_accel_{x,y,z}_calibbias changes is added as the chip does:
(register - factory) in units of 1/2048 g, bit 0 ignored.

It reacts to the attribute writes libiio makes, as the driver does, and
writes scan records into the FIFO that stands for /dev/iio:device0.
"""

import ctypes
import errno
import fcntl
import json
import math
import os
import random
import select
import socket
import struct
import time
from decimal import Decimal, InvalidOperation

import mpu6050_gyro as gyro
import mpu6050_thermal as thermal
import mpu6050_tree as tree

G0 = 9.80665
NOISE_DENSITY_G = 400e-6  # g/sqrt(Hz), MPU6050 datasheet
DLPF_BANDWIDTHS = (5, 10, 21, 44, 94, 184)  # Hz, the driver picks one <= rate/2
RAW_REFRESH_MAX_HZ = 100
F_SETPIPE_SZ = 1031
IN_CLOSE_WRITE = 0x8
FAN_CLOEXEC = 0x1
FAN_NONBLOCK = 0x2
FAN_CLASS_CONTENT = 0x4
FAN_MARK_ADD = 0x1
FAN_MARK_MOUNT = 0x10
FAN_OPEN_PERM = 0x10000
FAN_ALLOW = 0x1
AT_FDCWD = -100
FAN_METADATA = struct.Struct("IBBHQii")
IN_NONBLOCK = 0o4000
IN_CLOEXEC = 0o2000000

_libc = ctypes.CDLL(None, use_errno=True)
_libc.fanotify_mark.argtypes = [ctypes.c_int, ctypes.c_uint, ctypes.c_uint64, ctypes.c_int,
                                ctypes.c_char_p]


def mat_inverse(m):
    (a, b, c), (d, e, f), (g, h, i) = m
    det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
    adj = [
        [e * i - f * h, c * h - b * i, b * f - c * e],
        [f * g - d * i, a * i - c * g, c * d - a * f],
        [d * h - e * g, b * g - a * h, a * e - b * d],
    ]
    return [[v / det for v in row] for row in adj]


def mat_vec(m, v):
    return [sum(m[r][c] * v[c] for c in range(3)) for r in range(3)]


def true_model(seed):
    """A sensor within the MPU6050 datasheet: sensitivity +-3 %, cross-axis
    +-2 %, zero-g offset +-50 mg (x, y) and +-80 mg (z); kept inside those
    limits with margin so that plausibility checks accept a correct fit."""
    rng = random.Random(seed)
    s = [[0.0] * 3 for _ in range(3)]
    for i in range(3):
        s[i][i] = 1.0 + rng.uniform(-0.025, 0.025)
    for i, j in ((0, 1), (0, 2), (1, 2)):
        s[i][j] = s[j][i] = rng.uniform(-0.012, 0.012)
    o = [rng.uniform(-0.035, 0.035) * G0, rng.uniform(-0.035, 0.035) * G0,
         rng.uniform(-0.06, 0.06) * G0]
    return s, o


def parse_fixpoint(text, digits):
    """The kernel's iio_str_to_fixpoint for "0.xxxxxx": the integer and the
    fraction in 10^-digits units, extra digits truncated; None if malformed."""
    try:
        value = Decimal(text)
    except InvalidOperation:
        return None
    if not value.is_finite() or value < 0:
        return None
    integer = int(value)
    fraction = int((value - integer) * (10 ** digits))
    return integer, fraction


def parse_int(text):
    try:
        return int(text, 0)
    except ValueError:
        return None


class Simulator:
    def __init__(self, device, fifo_path, truth, listen, seed, gravity, rate_hz=None):
        self.dev = device
        self.fifo_path = fifo_path
        self.listen = listen
        self.clients = {}
        self.rng = random.Random(seed ^ 0x5EED)
        self.s_true = truth["S_true"]
        self.o_true = truth["O_true"]
        # A lasting step of the offset after the truth was written, at every
        # temperature (age, a knock; the thermal drift is apart): `offset`.
        self.o_drift = [0.0, 0.0, 0.0]
        self.s_inv = mat_inverse(self.s_true)
        self.gravity = gravity
        self.thermal = thermal.ThermalModel(truth.get("thermal", {}), time.monotonic())
        self.gyro = gyro.Gyro(truth.get("gyro") or gyro.default_truth(seed), seed)
        self.motion = gyro.Motion([0.0, 0.0, 1.0])
        self.shake = 0.0
        self.shake_phase = [self.rng.uniform(0, 2 * math.pi) for _ in range(9)]
        self.mode = "normal"
        self.frozen = None
        self.frozen_gyro = None
        self.present = True
        self.written = 0
        self.dropped = 0
        self.sessions = 0
        self.last_written = {}
        self.wd = {}
        self.inotify = _libc.inotify_init1(IN_NONBLOCK | IN_CLOEXEC)
        if self.inotify < 0:
            raise OSError(ctypes.get_errno(), "inotify_init1")
        self.fifo = -1
        self.fanotify = -1
        self.sync_opens = 0
        self._reset_device_state()
        if rate_hz:
            self._set_rate(int(rate_hz))
        self._watch()
        if self.dev.buffered:
            self._open_fifo()

    def watch_opens(self, mount_point):
        """Make every open of the tree wait until earlier writes are handled.

        sysfs answers a write synchronously: reading an attribute right after
        writing it shows what the driver made of it.  Plain files cannot,
        so every open below mount_point asks us first (fanotify permission
        events) and we apply the pending writes before allowing it.  Our own
        I/O goes through another mount of the same tmpfs, which is not
        watched.  Returns False where the kernel has no permission events;
        writes are then normalised a moment later instead."""
        fd = _libc.fanotify_init(FAN_CLASS_CONTENT | FAN_CLOEXEC | FAN_NONBLOCK,
                                 os.O_RDONLY | os.O_CLOEXEC | os.O_LARGEFILE)
        if fd < 0:
            return False
        if _libc.fanotify_mark(fd, FAN_MARK_ADD | FAN_MARK_MOUNT, FAN_OPEN_PERM, AT_FDCWD,
                               mount_point.encode()) != 0:
            os.close(fd)
            return False
        self.fanotify = fd
        return True

    def _sync_open(self):
        try:
            data = os.read(self.fanotify, 4096)
        except BlockingIOError:
            return
        self._read_inotify()  # the writes that happened before these opens
        off = 0
        while off + FAN_METADATA.size <= len(data):
            event_len, _v, _r, _mlen, _mask, fd, _pid = FAN_METADATA.unpack_from(data, off)
            off += event_len or FAN_METADATA.size
            if fd >= 0:
                os.write(self.fanotify, struct.pack("iI", fd, FAN_ALLOW))
                os.close(fd)
                self.sync_opens += 1

    # ----- device state -------------------------------------------------

    def _reset_device_state(self):
        self.divider = 1000 // 50 - 1
        self.accel_scale = tree.ACCEL_SCALES[0]
        self.anglvel_scale = tree.ANGLVEL_SCALES[3]
        self.enabled = False
        self.buffer_length = 2
        self.watermark = 1
        self.scan_enabled = set()
        self.fields = []
        self.record_bytes = 0
        self.trigger_ok = True
        self.k = 0
        self.mono0 = 0
        self.real0 = 0
        self.next_raw = 0.0
        self.last_written = {}
        self.pinned = {}
        self.delivered_hz = None  # "deliver HZ": the chip's real rate, whatever sampling_frequency says
        # The offset registers: the factory trim at power-up (plug).
        self.accel_offset = list(tree.ACCEL_FACTORY_OFFSETS)
        for rel in tree.WATCHED:
            path = self.dev.path(rel)
            if os.path.exists(path):
                self.last_written[rel] = tree.read_attr(path)

    @property
    def period_ns(self):
        if self.delivered_hz:
            return round(1e9 / self.delivered_hz)  # a driver whose sampling_frequency is wrong
        return (self.divider + 1) * 1_000_000  # the chip runs at 1 kHz / (divider + 1)

    def _set_delivery(self, hz):
        """Records come at `hz` (None: at sampling_frequency) from the next
        one on, their timestamps continuing from the last one written."""
        if self.enabled:
            next_real = self.real0 + (self.k + 1) * self.period_ns
            next_mono = self.mono0 + (self.k + 1) * self.period_ns
        self.delivered_hz = hz
        if self.enabled:
            self.real0 = next_real - (self.k + 1) * self.period_ns
            self.mono0 = next_mono - (self.k + 1) * self.period_ns

    @property
    def rate_hz(self):
        return 1e9 / self.period_ns

    @property
    def scale(self):
        return self.accel_scale * 1e-6

    @property
    def anglvel_scale_rad(self):
        return self.anglvel_scale * 1e-9

    def _bandwidth(self):
        bandwidth = DLPF_BANDWIDTHS[0]
        for bw in DLPF_BANDWIDTHS:
            if bw <= self.rate_hz / 2:
                bandwidth = bw
        return bandwidth

    def _sigma_counts(self):
        return NOISE_DENSITY_G * G0 * math.sqrt(self._bandwidth()) / self.scale

    def _write(self, rel, text):
        tree.write_attr(self.dev.path(rel), text)
        self.last_written[rel] = text.strip()

    def _set_rate(self, hz):
        self.divider = 1000 // hz - 1
        self._write("sampling_frequency", str(1000 // (self.divider + 1)))

    def _watch(self):
        self.wd = {}
        for rel in tree.WATCHED:
            path = self.dev.path(rel)
            if not os.path.exists(path):
                continue
            wd = _libc.inotify_add_watch(self.inotify, path.encode(), IN_CLOSE_WRITE)
            if wd >= 0:
                self.wd[wd] = rel

    def _open_fifo(self):
        if not os.path.exists(self.fifo_path):
            os.mkfifo(self.fifo_path, 0o660)
        # O_RDWR: a FIFO opened for both never blocks and never hits ENXIO,
        # and lets us drain it on buffer edges as the driver resets its fifo.
        self.fifo = os.open(self.fifo_path, os.O_RDWR | os.O_NONBLOCK | os.O_CLOEXEC)

    def _drain(self):
        if self.fifo < 0:
            return
        try:
            while os.read(self.fifo, 65536):
                pass
        except BlockingIOError:
            pass

    # ----- attribute writes ---------------------------------------------

    def handle_write(self, rel):
        path = self.dev.path(rel)
        try:
            text = tree.read_attr(path)
        except FileNotFoundError:
            return
        if rel in self.pinned:
            self._write(rel, self.pinned[rel])  # a broken driver: always reads this
            return
        if text == self.last_written.get(rel):
            return  # our own write, or nothing changed
        old = self.last_written.get(rel, "")
        if rel == "sampling_frequency":
            hz = parse_int(text)
            if hz is not None and 4 <= hz <= 1000 and not self.enabled:
                self._set_rate(hz)
            else:
                self._write(rel, old)  # the driver answers EINVAL/EBUSY
        elif rel == "in_accel_scale":
            fp = parse_fixpoint(text, 6)
            if fp and fp[0] == 0 and fp[1] in tree.ACCEL_SCALES and not self.enabled:
                self.accel_scale = fp[1]
                self._write(rel, tree.format_micro(fp[1]))
            else:
                self._write(rel, old)
        elif rel == "in_anglvel_scale":
            fp = parse_fixpoint(text, 9)
            if fp and fp[0] == 0 and fp[1] in tree.ANGLVEL_SCALES and not self.enabled:
                self.anglvel_scale = fp[1]
                self._write(rel, tree.format_micro(fp[1], 9))
            else:
                self._write(rel, old)
        elif rel == "trigger/current_trigger":
            # validate_trigger accepts only the device's own trigger; "" detaches.
            if text in (self.dev.trigger_name, "") and not self.enabled:
                self.trigger_ok = text == self.dev.trigger_name
                self._write(rel, text)
            else:
                self._write(rel, old)
        elif rel in ("buffer/length", "buffer/watermark"):
            value = parse_int(text)
            if value is not None and value >= 1 and not self.enabled:
                if rel == "buffer/length":
                    self.buffer_length = value
                else:
                    self.watermark = value
                self._write(rel, str(value))
            else:
                self._write(rel, old)
        elif rel.endswith("_calibbias"):
            value = parse_int(text)
            # write_raw claims direct mode: EBUSY while the buffer runs.
            if value is not None and -32768 <= value <= 32767 and not self.enabled:
                self._write(rel, str(value))
                if rel.startswith("in_accel_"):
                    self.accel_offset["xyz".index(rel[len("in_accel_")])] = value
            else:
                self._write(rel, old)
        elif rel.startswith("scan_elements/"):
            value = parse_int(text)
            if value in (0, 1) and not self.enabled:
                self._write(rel, str(value))
            else:
                self._write(rel, old)
        elif rel == "buffer/enable":
            value = parse_int(text)
            if value not in (0, 1):
                self._write(rel, old)
                return
            self._write(rel, str(value))
            # Every write is an edge for us: libiio always writes 0 before 1.
            self._stop_buffer()
            if value == 1:
                self._start_buffer()

    def _start_buffer(self):
        self.scan_enabled = set()
        for name, _i, _s, _t in self.dev.channels:
            try:
                if tree.read_attr(self.dev.path("scan_elements/%s_en" % name)) == "1":
                    self.scan_enabled.add(name)
            except FileNotFoundError:
                pass  # a test removed the scan element
        self.fields, self.record_bytes = tree.layout(self.scan_enabled)
        if not self.fields or not self.trigger_ok:
            # The driver refuses to enable a buffer with no channels/trigger.
            self._write("buffer/enable", "0")
            return
        self._drain()
        try:
            fcntl.fcntl(self.fifo, F_SETPIPE_SZ, max(4096, self.buffer_length * self.record_bytes))
        except OSError:
            pass
        self.enabled = True
        self.sessions += 1
        self.k = 0
        self.mono0 = time.monotonic_ns()
        self.real0 = time.clock_gettime_ns(time.CLOCK_REALTIME)

    def _stop_buffer(self):
        if self.enabled:
            self.enabled = False
        self._drain()

    # ----- the sensor model ---------------------------------------------

    def _next_sample_mono(self):
        """When the next sample is taken (the monotonic clock, s): where a
        change of motion starts, so that the mark's sample is its first."""
        if self.enabled:
            return (self.mono0 + (self.k + 1) * self.period_ns) * 1e-9
        return time.monotonic()

    def specific_force(self, t, direction):
        a = [self.gravity * c for c in direction]
        if self.shake > 0:
            for axis in range(3):
                p = self.shake_phase[axis * 3: axis * 3 + 3]
                a[axis] += self.shake * (0.5 * math.sin(2 * math.pi * 2.3 * t + p[0])
                                         + 0.3 * math.sin(2 * math.pi * 3.7 * t + p[1])
                                         + 0.2 * math.sin(2 * math.pi * 5.9 * t + p[2]))
        return a

    def offset_register_counts(self):
        """What the offset registers add, in output counts: one unit is
        1/2048 g at every full-scale range (8 counts at +-2 g); bit 0 is the
        chip's temperature-compensation flag and adds nothing."""
        per_unit = 8 >> tree.ACCEL_SCALES.index(self.accel_scale)
        return [((r >> 1) - (f >> 1)) * 2 * per_unit
                for r, f in zip(self.accel_offset, tree.ACCEL_FACTORY_OFFSETS)]

    def reading(self, a, temp_c):
        """V (m/s^2) for specific force a at die temperature temp_c."""
        gain = self.thermal.gain(temp_c)
        shift = self.thermal.offset_shift(temp_c)
        return [gain * x + o + d + e for x, o, d, e in
                zip(mat_vec(self.s_inv, a), self.o_true, shift, self.o_drift)]

    def counts(self, t, mono_s):
        """t: the sample's timestamp (s), for the motion; mono_s: its time
        on the monotonic clock, for the temperature."""
        if self.mode == "freeze" and self.frozen is not None:
            return self.frozen
        a = self.specific_force(t, self.motion.at(mono_s)[0])
        v = self.reading(a, self.thermal.die_c(mono_s))
        if self.mode == "saturate":
            return [32767 if x >= 0 else -32768 for x in v]
        sigma = self._sigma_counts()
        out = []
        for x, added in zip(v, self.offset_register_counts()):
            c = round(x / self.scale + added + self.rng.gauss(0.0, sigma))
            out.append(max(-32768, min(32767, c)))
        if self.mode == "freeze":
            self.frozen = out
        return out

    def gyro_counts(self, mono_s):
        """The gyro's counts for the sample taken at mono_s (monotonic, s)."""
        if self.mode == "freeze" and self.frozen_gyro is not None:
            return self.frozen_gyro
        out = self.gyro.counts(self.motion.at(mono_s)[1], self.thermal.die_c(mono_s),
                               self.anglvel_scale_rad, self._bandwidth(),
                               rails=self.mode == "saturate")
        if self.mode == "freeze":
            self.frozen_gyro = out
        return out

    def true_counts(self):
        """The noise-free reading for the current pose and temperature (for
        status), with what the offset registers add."""
        now = time.monotonic()
        a = self.specific_force(0, self.motion.at(now)[0])
        v = self.reading(a, self.thermal.die_c(now))
        return [x / self.scale + added for x, added in zip(v, self.offset_register_counts())]

    def true_gyro_counts(self):
        """The gyro's noise-free counts now (for status)."""
        now = time.monotonic()
        w = self.gyro.reading(self.motion.at(now)[1], self.thermal.die_c(now))
        return [x / self.anglvel_scale_rad for x in w]

    def record(self, k):
        t_ns = self.real0 + (k + 1) * self.period_ns
        mono_s = (self.mono0 + (k + 1) * self.period_ns) * 1e-9
        c = self.counts(t_ns * 1e-9, mono_s)
        w = self.gyro_counts(mono_s)
        values = {
            "in_accel_x": c[0], "in_accel_y": c[1], "in_accel_z": c[2],
            "in_temp": self.thermal.raw(mono_s, self.rng),
            "in_anglvel_x": w[0], "in_anglvel_y": w[1], "in_anglvel_z": w[2],
        }
        buf = bytearray(self.record_bytes)
        for name, offset, size in self.fields:
            if name == "in_timestamp":
                struct.pack_into("<q", buf, offset, t_ns)
            else:
                struct.pack_into(">h", buf, offset, values[name])
        return bytes(buf)

    def produce(self, now_ns):
        """Write every record that is due by now (catching up after a late
        wake-up), dropping those that do not fit like the chip's FIFO."""
        due = (now_ns - self.mono0) // self.period_ns
        # The kernel wakes poll() only once `watermark` samples wait (libiio
        # sets it to its buffer size): hand them over in such groups, whole
        # groups only (a FIFO is readable with any byte in it; the kernel's
        # buffer is not, below the watermark), even when catching up.
        group = max(1, min(self.watermark, self.buffer_length))
        if due - self.k < group:
            return
        due = self.k + (due - self.k) // group * group
        batch = []
        while self.k < due:
            batch.append(self.record(self.k))
            self.k += 1
        per_write = max(1, 4096 // self.record_bytes)  # <= PIPE_BUF: atomic
        for i in range(0, len(batch), per_write):
            chunk = batch[i:i + per_write]
            try:
                os.write(self.fifo, b"".join(chunk))
                self.written += len(chunk)
            except BlockingIOError:
                for rec in chunk:
                    try:
                        os.write(self.fifo, rec)
                        self.written += 1
                    except BlockingIOError:
                        self.dropped += 1

    def refresh_raw(self):
        now = time.monotonic()
        c = self.counts(now, now)
        values = [("in_accel_%s_raw" % axis, value) for axis, value in zip("xyz", c)]
        if self.dev.gyro:
            values += [("in_anglvel_%s_raw" % axis, value)
                       for axis, value in zip("xyz", self.gyro_counts(now))]
        values.append(("in_temp_raw", self.thermal.raw(now, self.rng)))
        for rel, value in values:
            if rel not in self.pinned and os.path.exists(self.dev.path(rel)):
                self._write(rel, str(value))

    # ----- control ------------------------------------------------------

    def status(self):
        return {
            "present": self.present, "name": self.dev.name, "buffered": self.dev.buffered,
            "buffer_enabled": self.enabled, "rate_hz": self.rate_hz,
            "sampling_frequency": 1000 // (self.divider + 1), "scale": self.scale,
            "gravity": self.gravity, "direction": self.motion.at(time.monotonic())[0],
            "angular_rate": self.motion.at(time.monotonic())[1], "shake": self.shake,
            "mode": self.mode, "written": self.written, "dropped": self.dropped,
            "sessions": self.sessions, "synchronous_writes": self.fanotify >= 0, "record_bytes": self.record_bytes, "watermark": self.watermark,
            "scan": [f[0] for f in self.fields], "next_seq": self.k,
            "next_t_ns": self.real0 + (self.k + 1) * self.period_ns if self.enabled else None,
            "true_counts": self.true_counts(), "offset_drift": self.o_drift,
            "gyro": self.dev.gyro, "anglvel_scale": self.anglvel_scale_rad,
            "true_gyro_counts": self.true_gyro_counts(),
            "temperature": self.thermal.status(time.monotonic()),
            "accel_offset": self.accel_offset,
            "offset_counts": self.offset_register_counts(),
        }

    def _mark(self):
        """Which sample is the first one to see a change: seq and timestamp.
        With the buffer off the raw attributes change at once."""
        if not self.enabled:
            if self.present:
                self.refresh_raw()
            return "seq=0 t_ns=0"
        return "seq=%d t_ns=%d" % (self.k, self.real0 + (self.k + 1) * self.period_ns)

    def command(self, line):
        words = line.split()
        if not words:
            return "error empty command"
        cmd, args = words[0], words[1:]
        try:
            if cmd == "orient" and len(args) == 3:
                v = [float(a) for a in args]
                n = math.sqrt(sum(x * x for x in v))
                if not n > 0 or not math.isfinite(n):
                    return "error orient needs a non-zero finite vector"
                self.motion.set(v)
                self.frozen = None
                self.frozen_gyro = None
                return "ok " + self._mark()
            if cmd == "turn" and len(args) == 4:
                # The board turns from where it is to direction X Y Z over
                # SECONDS, from the next sample on; the gyro sees the rate.
                self.motion.turn(self._next_sample_mono(), args[:3], args[3])
                return "ok " + self._mark()
            if cmd == "rotate" and len(args) == 4:
                # The board spins at WX WY WZ rad/s (sensor frame) for SECONDS.
                self.motion.rotate(self._next_sample_mono(), args[:3], args[3])
                return "ok " + self._mark()
            if cmd == "shake" and len(args) == 1:
                amp = float(args[0])
                if not (amp >= 0 and math.isfinite(amp)):
                    return "error shake needs an amplitude >= 0 (m/s^2)"
                self.shake = amp
                return "ok " + self._mark()
            if cmd == "still" and not args:
                # No shake, and no rotation: the board rests where it is now.
                self.shake = 0.0
                self.motion.set(self.motion.at(self._next_sample_mono())[0])
                return "ok " + self._mark()
            if cmd in ("saturate", "freeze", "normal") and not args:
                self.mode = cmd
                self.frozen = None
                self.frozen_gyro = None
                return "ok " + self._mark()
            if cmd == "offset" and len(args) == 3:
                # The offset moves by D (m/s^2) from O_true, from the next
                # sample on ("offset 0 0 0": back); the truth file keeps O_true.
                d = [float(a) for a in args]
                if not all(math.isfinite(x) and abs(x) <= 2.0 for x in d):
                    return "error offset needs three finite values within +-2 m/s^2"
                self.o_drift = d
                return "ok " + self._mark()
            if cmd == "clockjump" and len(args) == 1:
                # The clock the driver stamps with (realtime) is stepped, as
                # by settimeofday or an NTP step: later records jump by NS.
                self.real0 += int(args[0])
                return "ok " + self._mark()
            if cmd == "deliver" and len(args) == 1:
                # The chip delivers at HZ while sampling_frequency keeps
                # saying what was asked ("deliver off": back to it).
                hz = None if args[0] == "off" else float(args[0])
                if hz is not None and not (0.5 <= hz <= 1000):
                    return "error deliver needs 0.5-1000 Hz or off"
                self._set_delivery(hz)
                return "ok " + self._mark()
            if cmd == "temperature":
                state = self.thermal.command(args, time.monotonic())
                if state is not None:
                    return "ok " + json.dumps(state)
                self.frozen = None
                return "ok " + self._mark()
            if cmd == "unplug" and not args:
                self.unplug()
                return "ok"
            if cmd == "plug" and not args:
                self.plug()
                return "ok"
            if cmd == "status" and not args:
                return "ok " + json.dumps(self.status())
            if cmd == "attr" and len(args) >= 1:
                # Test hook: put raw (possibly malformed) text in a file, as a
                # broken driver would, bypassing the driver's normalisation.
                rel = self._safe_rel(args[0])
                self.pinned[rel] = " ".join(args[1:])
                self._write(rel, self.pinned[rel])
                if rel in tree.WATCHED:
                    self._watch()
                return "ok"
            if cmd == "remove" and len(args) == 1:
                rel = self._safe_rel(args[0])
                os.unlink(self.dev.path(rel))
                self.last_written.pop(rel, None)
                return "ok"
            if cmd == "restore" and not args:
                self.o_drift = [0.0, 0.0, 0.0]
                self.unplug()
                self.plug()
                # A fresh part at the temperature the emulator started with.
                self.thermal.reset(time.monotonic())
                return "ok"
        except (ValueError, OSError) as e:
            return "error %s: %s" % (cmd, e)
        return "error unknown command or wrong arguments: %s" % line.strip()

    @staticmethod
    def _safe_rel(rel):
        if rel.startswith("/") or ".." in rel.split("/"):
            raise ValueError("path must stay inside the device directory")
        return rel

    def unplug(self):
        if not self.present:
            return
        self.dev.unlink()
        self.enabled = False
        if self.fifo >= 0:
            os.close(self.fifo)
            self.fifo = -1
        try:
            os.unlink(self.fifo_path)
        except FileNotFoundError:
            pass
        self.present = False

    def plug(self):
        if self.present:
            return
        self.thermal.power_cycle(time.monotonic())
        self.accel_offset = list(tree.ACCEL_FACTORY_OFFSETS)  # a power cycle reloads the trim
        self.dev.build(raw=[round(c) for c in self.true_counts()],
                       temp_raw=self.thermal.raw(time.monotonic()))
        self._reset_device_state()
        self._watch()
        if self.dev.buffered:
            self._open_fifo()
        self.dev.link()
        self.present = True

    # ----- main loop ----------------------------------------------------

    def _read_inotify(self):
        try:
            data = os.read(self.inotify, 65536)
        except BlockingIOError:
            return
        off = 0
        while off + 16 <= len(data):
            wd, mask, _cookie, length = struct.unpack_from("iIII", data, off)
            off += 16 + length
            rel = self.wd.get(wd)
            if rel and mask & IN_CLOSE_WRITE and self.present:
                self.handle_write(rel)

    def _serve_client(self, conn):
        try:
            data = conn.recv(4096)
        except OSError:
            data = b""
        if not data:
            conn.close()
            del self.clients[conn]
            return
        pending = self.clients[conn] + data
        while b"\n" in pending:
            line, pending = pending.split(b"\n", 1)
            reply = self.command(line.decode(errors="replace"))
            try:
                conn.sendall((reply + "\n").encode())
            except OSError:
                break
        self.clients[conn] = pending

    def run(self):
        while True:
            now = time.monotonic_ns()
            timeout = 0.1
            if self.enabled and self.present:
                self.produce(now)
                group = max(1, min(self.watermark, self.buffer_length))
                next_due = self.mono0 + (self.k + group) * self.period_ns
                # Wake when the next group is due, as the kernel does at the
                # watermark (counted from now, after this iteration's work:
                # a timeout counted from before it would lag the reader by
                # a period on average), but never more often than every
                # millisecond: a batch keeps the exact timestamps.
                timeout = max(0.001, (next_due - time.monotonic_ns()) / 1e9)
            elif self.present:
                interval = 1.0 / min(self.rate_hz, RAW_REFRESH_MAX_HZ)
                if now / 1e9 >= self.next_raw:
                    self.refresh_raw()
                    self.next_raw = now / 1e9 + interval
                timeout = max(0.001, self.next_raw - time.monotonic_ns() / 1e9)
            fds = [self.listen, self.inotify] + list(self.clients)
            if self.fanotify >= 0:
                fds.append(self.fanotify)
            try:
                ready, _, _ = select.select(fds, [], [], timeout)
            except InterruptedError:
                continue
            for f in ready:
                if f is self.listen:
                    conn, _ = self.listen.accept()
                    self.clients[conn] = b""
                elif f == self.inotify:
                    self._read_inotify()
                elif f == self.fanotify:
                    self._sync_open()
                else:
                    self._serve_client(f)
