# SPDX-License-Identifier: LGPL-2.1-or-later
"""The guest side of the kernel rig: the emulated MPU6050 chip module and the
real inv_mpu6050 driver bound to it.

Runs inside the QEMU guest (see run-rig.sh), as root, with the host's tree
mounted read-only as /.  The chip's physics is set through its module
parameters; see tests/kernel/mpu6050_chip/mpu6050_chip.c for their meaning.
"""
import errno
import os
import subprocess
import time
from pathlib import Path

PARAMS = Path("/sys/module/mpu6050_chip/parameters")
IIO_DEVICES = Path("/sys/bus/iio/devices")
DRIVER = "inv-mpu6050-i2c"
DRIVER_MODULES = ["inv_mpu6050_i2c", "inv_mpu6050"]
LSB_PER_G = 16384
# One unit of the accelerometer offset registers (in_accel_*_calibbias) is
# 1/2048 g at every full scale: 8 counts at +-2 g.
OFFSET_UNIT_COUNTS = 8


# Small 3-vector and 3x3 helpers: the guest needs no numpy.
def mat_vec(m, v):
    return [sum(m[i][j] * v[j] for j in range(3)) for i in range(3)]


def norm(v):
    return sum(x * x for x in v) ** 0.5


def run(*cmd: str, check: bool = True) -> subprocess.CompletedProcess:
    proc = subprocess.run(cmd, text=True, capture_output=True)
    if check and proc.returncode:
        raise RuntimeError(f"Failed to run {' '.join(cmd)}: exit {proc.returncode}: {proc.stderr.strip()}")
    return proc


def wait_for(predicate, what: str, deadline_s: float = 10.0, period_s: float = 0.02):
    """Poll until predicate() is truthy: the guest is slow and its speed varies.
    A predicate that starts a program (systemctl, busctl) wants a longer
    period, or the polling itself starves what it waits for."""
    end = time.monotonic() + deadline_s
    while True:
        value = predicate()
        if value:
            return value
        if time.monotonic() > end:
            raise TimeoutError(f"gave up waiting for {what}")
        time.sleep(period_s)


def find_device(name: str = "mpu6050"):
    for entry in sorted(IIO_DEVICES.glob("iio:device*")):
        try:
            if (entry / "name").read_text().strip() == name:
                return entry
        except OSError:
            continue
    return None


def calibbias(device: Path) -> list:
    """The accelerometer offset registers, read through the driver."""
    return [int(read_attr(device / f"in_accel_{axis}_calibbias")) for axis in "xyz"]


def find_trigger(name: str):
    for entry in sorted(IIO_DEVICES.glob("trigger*")):
        if (entry / "name").read_text().strip() == name:
            return entry
    return None


def read_attr(path: Path) -> str:
    return path.read_text().strip()


def write_attr(path: Path, value) -> None:
    """One write(2) of the whole value, as a program would; raises OSError."""
    fd = os.open(path, os.O_WRONLY)
    try:
        os.write(fd, f"{value}\n".encode())
    finally:
        os.close(fd)


def write_errno(path: Path, value) -> int:
    """The errno of writing value to path, 0 on success."""
    try:
        write_attr(path, value)
    except OSError as e:
        return e.errno
    return 0


def read_errno(path: Path) -> int:
    try:
        path.read_text()
    except OSError as e:
        return e.errno
    return 0


class Chip:
    """The emulated chip and its true physics."""

    def __init__(self, module: str):
        self.module = module

    # Loading and unloading -------------------------------------------------
    def load(self, **params) -> Path:
        run("modprobe", DRIVER)
        args = [f"{k}={v}" for k, v in params.items()]
        run("insmod", self.module, *args)
        return self.wait_device()

    def unload(self) -> None:
        run("rmmod", "mpu6050_chip", check=False)
        for module in DRIVER_MODULES:
            run("rmmod", module, check=False)

    def unbind_driver(self) -> None:
        run("rmmod", DRIVER_MODULES[0])
        wait_for(lambda: find_device() is None, "the IIO device to go away")

    def bind_driver(self) -> Path:
        run("modprobe", DRIVER)
        return self.wait_device()

    @staticmethod
    def wait_device() -> Path:
        return wait_for(find_device, "the mpu6050 IIO device")

    # Physics ---------------------------------------------------------------
    @staticmethod
    def _read_vector(name: str) -> list:
        text = (PARAMS / name).read_text().strip()
        return [float(v) for v in text.split(",")]

    @staticmethod
    def _write_vector(name: str, values) -> None:
        write_attr(PARAMS / name, ",".join(str(int(round(v))) for v in values))

    def set_accel(self, g_vector) -> None:
        """True specific force in g, sensor frame (flat, Z up: 0, 0, 1)."""
        self._write_vector("accel", [v * 1e6 for v in g_vector])

    def accel(self) -> list:
        return [v / 1e6 for v in self._read_vector("accel")]

    def gain(self) -> list:
        flat = [v / 1e6 for v in self._read_vector("gain")]
        return [flat[0:3], flat[3:6], flat[6:9]]

    def offset_g(self) -> list:
        return [v / 1e6 for v in self._read_vector("offset")]

    def set_temperature(self, celsius: float) -> None:
        write_attr(PARAMS / "temp", int(round(celsius * 1000)))

    def temperature(self) -> float:
        return int(read_attr(PARAMS / "temp")) / 1000

    def set_temp_drift(self, mg_per_c) -> None:
        """Zero-g drift per axis in mg/degC from 25 degC."""
        self._write_vector("temp_drift", [v * 1000 for v in mg_per_c])

    def temp_drift_g(self) -> list:
        return [v / 1e6 for v in self._read_vector("temp_drift")]

    @staticmethod
    def expected_temp_raw(celsius: float) -> int:
        """TEMP_OUT: the datasheet's degC = raw / 340 + 36.53."""
        return round(340 * celsius - 12420.2)

    def set_noise(self, micro_g: int) -> None:
        write_attr(PARAMS / "noise", micro_g)

    def noise(self) -> int:
        return int(read_attr(PARAMS / "noise"))

    def counter(self, name: str) -> int:
        return int(read_attr(PARAMS / name))

    def trim(self) -> list:
        """The offset registers' factory trim (what they hold after a reset)."""
        return [int(v) for v in self._read_vector("trim")]

    def expected_counts(self, g_vector, full_scale: int = 0, registers=None) -> list:
        """What the chip outputs for g_vector without noise, with the offset
        registers holding `registers` (None: the factory trim)."""
        lsb = LSB_PER_G >> full_scale
        dt = self.temperature() - 25
        g = [x + o + d * dt for x, o, d in zip(mat_vec(self.gain(), g_vector), self.offset_g(),
                                             self.temp_drift_g())]
        added = [0, 0, 0]
        if registers is not None:
            # Bit 0 is the temperature-compensation flag, not offset.
            added = [((r & ~1) - (t & ~1)) * (OFFSET_UNIT_COUNTS >> full_scale)
                     for r, t in zip(registers, self.trim())]
        return [max(-32768, min(32767, round(v * lsb) + a)) for v, a in zip(g, added)]

    def truth(self, scale: float, gravity: float):
        """S^-1 and O (m/s^2) of the model A = S (V - O), V = counts * scale,
        that a calibration must find when 1 g of true specific force reads as
        |A| = gravity: V = S^-1 A + O."""
        k = scale * LSB_PER_G / gravity
        s_inverse = [[k * v for v in row] for row in self.gain()]
        return s_inverse, [o * LSB_PER_G * scale for o in self.offset_g()]


def errno_name(code: int) -> str:
    return errno.errorcode.get(code, str(code))
