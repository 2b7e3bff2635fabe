# SPDX-License-Identifier: LGPL-2.1-or-later
"""The sysfs tree the kernel inv_mpu6050 driver (Linux ~6.1) exposes, as files.

Everything here follows docs/inv_mpu6050-abi.md.  libiio's local backend
drops the last byte of every attribute it reads, so every value ends in a
newline, exactly as sysfs prints them.

Files are rewritten in place (pwrite + ftruncate), never replaced: libiio
stat()s every entry it has just read from the directory and aborts the whole
context when one vanishes in between.
"""

import os

ACCEL_SCALES = (598, 1196, 2392, 4785)  # micro m/s^2 per LSB, +-2/4/8/16 g
ANGLVEL_SCALES = (133090, 266181, 532362, 1064724)  # nano rad/s per LSB
RATE_AVAILABLE = "10 20 50 100 200 500"
TEMP_OFFSET = 12420
TEMP_SCALE = "2.941176"
IDENTITY_MATRIX = "1, 0, 0; 0, 1, 0; 0, 0, 1"
# The accelerometer offset registers' factory trim (XA_OFFS ... ZA_OFFS, what
# in_accel_{x,y,z}_calibbias read after power-up): values of the size real
# parts show, with bit 0 (reserved by the chip) both set and clear.
ACCEL_FACTORY_OFFSETS = (-2915, 1601, 1234)
DEPRECATED_MATRIX = "0, 0, 0; 0, 0, 0; 0, 0, 0"

# (scan-element name, scan index, storage bytes, type string)
SCAN_CHANNELS = (
    ("in_accel_x", 0, 2, "be:s16/16>>0"),
    ("in_accel_y", 1, 2, "be:s16/16>>0"),
    ("in_accel_z", 2, 2, "be:s16/16>>0"),
    ("in_temp", 3, 2, "be:s16/16>>0"),
    ("in_anglvel_x", 4, 2, "be:s16/16>>0"),
    ("in_anglvel_y", 5, 2, "be:s16/16>>0"),
    ("in_anglvel_z", 6, 2, "be:s16/16>>0"),
    ("in_timestamp", 7, 8, "le:s64/64>>0"),
)

# Files the simulator watches for writes, relative to the device directory.
WATCHED = (
    "sampling_frequency",
    "in_accel_scale",
    "in_anglvel_scale",
    "in_accel_x_calibbias",
    "in_accel_y_calibbias",
    "in_accel_z_calibbias",
    "buffer/enable",
    "buffer/length",
    "buffer/watermark",
    "trigger/current_trigger",
) + tuple("scan_elements/%s_en" % c[0] for c in SCAN_CHANNELS)


def format_micro(value, digits=6):
    return "0.%0*d" % (digits, value)


def write_attr(path, text):
    """Rewrite a file in place so that a concurrent reader never sees it
    missing or empty (libiio turns an empty read into EIO)."""
    data = text.encode() if text.endswith("\n") else (text + "\n").encode()
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_CLOEXEC, 0o644)
    try:
        os.pwrite(fd, data, 0)
        os.ftruncate(fd, len(data))
    finally:
        os.close(fd)
    return data


def read_attr(path):
    """What a writer left in a file: libiio writes the terminating NUL too."""
    with open(path, "rb") as f:
        data = f.read()
    return data.replace(b"\0", b"").decode(errors="replace").strip()


def layout(enabled):
    """Scan record layout for the enabled scan elements: the IIO core packs
    them in index order, each aligned to its own size, and pads the record to
    the largest element.  Returns ([(name, offset, bytes)], record_bytes)."""
    fields = []
    offset = 0
    largest = 1
    for name, _index, size, _type in SCAN_CHANNELS:
        if name not in enabled:
            continue
        offset = (offset + size - 1) // size * size
        fields.append((name, offset, size))
        offset += size
        largest = max(largest, size)
    return fields, (offset + largest - 1) // largest * largest if fields else 0


class DeviceTree:
    """Builds (and rebuilds, on 'plug') the device and trigger directories."""

    def __init__(self, root, name="mpu6050", buffered=True, device_id=0, io_root=None,
                 gyro=True):
        """root: where readers find the tree (the /sys/bus symlinks point
        there); io_root: another mount of the same files for our own I/O,
        so that it stays outside the open-permission watch (see
        Simulator._sync_open); gyro False: a part without the anglvel
        channels (an accelerometer alone)."""
        self.root = root
        self.gyro = gyro
        self.channels = tuple(c for c in SCAN_CHANNELS
                              if gyro or not c[0].startswith("in_anglvel"))
        self.io_root = io_root or root
        self.name = name
        self.buffered = buffered
        self.device_id = device_id
        self.dev_name = "iio:device%d" % device_id
        rel_parent = os.path.join("devices", "platform", "soc", "i2c-1", "1-0068")
        self.device_dir = os.path.join(root, rel_parent, self.dev_name)
        self.trigger_dir = os.path.join(root, rel_parent, "trigger%d" % device_id)
        self.io_device_dir = os.path.join(self.io_root, rel_parent, self.dev_name)
        self.io_trigger_dir = os.path.join(self.io_root, rel_parent, "trigger%d" % device_id)
        self.bus_dir = os.path.join(self.io_root, "sys", "bus", "iio", "devices")
        self.trigger_name = "%s-dev%d" % (name, device_id)

    def path(self, rel):
        return os.path.join(self.io_device_dir, rel)

    def build(self, raw=(0, 0, 16384), temp_raw=-3920):
        """(Re)create every file with the values a fresh probe shows."""
        d = self.io_device_dir
        for sub in ("", "power") + (("buffer", "buffer0", "scan_elements", "trigger") if self.buffered else ()):
            os.makedirs(os.path.join(d, sub), exist_ok=True)
        os.makedirs(self.bus_dir, exist_ok=True)
        w = lambda rel, text: write_attr(os.path.join(d, rel), text)
        w("name", self.name)
        w("dev", "250:%d" % self.device_id)
        w("uevent", "MAJOR=250\nMINOR=%d\nDEVNAME=%s\nDEVTYPE=iio_device\nOF_NAME=imu\n"
          "OF_COMPATIBLE_0=invensense,%s\n" % (self.device_id, self.dev_name, self.name))
        w("current_timestamp_clock", "realtime")
        w("sampling_frequency", "50")
        w("sampling_frequency_available", RATE_AVAILABLE)
        for axis, value, trim in zip("xyz", raw, ACCEL_FACTORY_OFFSETS):
            w("in_accel_%s_raw" % axis, str(value))
            w("in_accel_%s_calibbias" % axis, str(trim))
            if self.gyro:
                w("in_anglvel_%s_raw" % axis, "0")
                w("in_anglvel_%s_calibbias" % axis, "0")
        w("in_accel_scale", format_micro(ACCEL_SCALES[0]))
        w("in_accel_scale_available", " ".join(format_micro(s) for s in ACCEL_SCALES))
        w("in_accel_mount_matrix", IDENTITY_MATRIX)
        w("in_accel_matrix", DEPRECATED_MATRIX)
        if self.gyro:
            w("in_anglvel_scale", format_micro(ANGLVEL_SCALES[3], 9))
            w("in_anglvel_scale_available", " ".join(format_micro(s, 9) for s in ANGLVEL_SCALES))
            w("in_anglvel_mount_matrix", IDENTITY_MATRIX)
            w("in_gyro_matrix", DEPRECATED_MATRIX)
        w("in_temp_raw", str(temp_raw))  # -3920: 25 degC
        w("in_temp_offset", str(TEMP_OFFSET))
        w("in_temp_scale", TEMP_SCALE)
        w("power/runtime_status", "active")
        if self.buffered:
            for buf in ("buffer", "buffer0"):
                w(buf + "/length", "2")
                w(buf + "/enable", "0")
                w(buf + "/watermark", "1")
                w(buf + "/data_available", "0")
                w(buf + "/direction", "in")
            for cname, index, _size, ctype in self.channels:
                for sub in ("scan_elements", "buffer0"):
                    w("%s/%s_en" % (sub, cname), "0")
                    w("%s/%s_index" % (sub, cname), str(index))
                    w("%s/%s_type" % (sub, cname), ctype)
            w("trigger/current_trigger", self.trigger_name)
            os.makedirs(self.io_trigger_dir, exist_ok=True)
            write_attr(os.path.join(self.io_trigger_dir, "name"), self.trigger_name)

    def link(self):
        """The device appears: triggers first, as the driver registers them."""
        if self.buffered:
            self._symlink(self.trigger_dir, "trigger%d" % self.device_id)
        self._symlink(self.device_dir, self.dev_name)

    def unlink(self):
        """The device disappears (module unloaded, board unplugged)."""
        for entry in (self.dev_name, "trigger%d" % self.device_id):
            try:
                os.unlink(os.path.join(self.bus_dir, entry))
            except FileNotFoundError:
                pass

    def _symlink(self, target, entry):
        link = os.path.join(self.bus_dir, entry)
        if not os.path.islink(link):
            os.symlink(target, link)
