# SPDX-License-Identifier: LGPL-2.1-or-later
"""Client for the emulated MPU6050's control socket (see docs/emulator.md).

    from emu_client import EmuClient
    emu = EmuClient()              # $ACCELCAL_EMU_CONTROL
    mark = emu.orient(0, 0, 1)     # {'seq': N, 't_ns': T}: first sample in the new pose
    emu.status()["written"]
    emu.temperature("warmup", 15, 60)  # the die warms by 15 degC, tau 60 s
    emu.temperature()["die_c"]
    emu.turn(1, 0, 0, 2.0)         # a rotation to a new pose over 2 s: the gyro sees its rate
    EmuClient.truth()              # $ACCELCAL_EMU_TRUTH: S_true, O_true, scale, gravity, rate, thermal, gyro

Each command is one line; each reply one line, "ok ..." or "error ...".
"""

import json
import os
import socket


class EmuError(RuntimeError):
    pass


class EmuClient:
    def __init__(self, path=None, timeout=10.0):
        path = path or os.environ.get("ACCELCAL_EMU_CONTROL")
        if not path:
            raise EmuError("ACCELCAL_EMU_CONTROL is not set: run under tests/emulator/emulated-mpu6050")
        self._sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self._sock.settimeout(timeout)
        self._sock.connect(path)
        self._file = self._sock.makefile("rb")

    def close(self):
        self._file.close()
        self._sock.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def command(self, line):
        """Send one command; returns the text after "ok", raises EmuError."""
        self._sock.sendall(line.strip().encode() + b"\n")
        reply = self._file.readline().decode().rstrip("\n")
        if reply == "ok" or reply.startswith("ok "):
            return reply[3:]
        raise EmuError(reply or "no reply from the emulator")

    @staticmethod
    def _mark(text):
        return {k: int(v) for k, v in (w.split("=", 1) for w in text.split())}

    def orient(self, x, y, z):
        return self._mark(self.command("orient %r %r %r" % (float(x), float(y), float(z))))

    def turn(self, x, y, z, seconds):
        """The board turns to direction (x, y, z) over seconds; the gyro sees it."""
        return self._mark(self.command("turn %r %r %r %r" % (float(x), float(y), float(z),
                                                             float(seconds))))

    def rotate(self, wx, wy, wz, seconds):
        """The board spins at (wx, wy, wz) rad/s, sensor frame, for seconds."""
        return self._mark(self.command("rotate %r %r %r %r" % (float(wx), float(wy), float(wz),
                                                               float(seconds))))

    def shake(self, amplitude):
        return self._mark(self.command("shake %r" % float(amplitude)))

    def still(self):
        return self._mark(self.command("still"))

    def saturate(self):
        return self._mark(self.command("saturate"))

    def freeze(self):
        return self._mark(self.command("freeze"))

    def normal(self):
        return self._mark(self.command("normal"))

    def offset(self, x, y, z):
        """The offset moves by (x, y, z) m/s^2 from O_true from now on."""
        return self._mark(self.command("offset %r %r %r" % (float(x), float(y), float(z))))

    def clockjump(self, ns):
        """Step the timestamp clock by ns (negative: backwards)."""
        return self._mark(self.command("clockjump %d" % int(ns)))

    def deliver(self, hz):
        """The chip delivers hz records a second whatever sampling_frequency
        says (None: what it says)."""
        return self._mark(self.command("deliver %s" % ("off" if hz is None else repr(float(hz)))))

    def temperature(self, *args):
        """temperature(): the thermal state (die_c, ambient_c, raw, ...);
        temperature("set", 40), ("ramp", 40, 60), ("curve", t1, c1, ...),
        ("warmup", rise, tau), ("drift", x, y, z[, qx, qy, qz]),
        ("sensitivity", ppm): a change, returning its mark."""
        reply = self.command(" ".join(["temperature"] + [str(a) for a in args]))
        return self._mark(reply) if args else json.loads(reply)

    def unplug(self):
        self.command("unplug")

    def plug(self):
        self.command("plug")

    def attr(self, name, value):
        """Put raw text in a device file (malformed-tree tests)."""
        self.command("attr %s %s" % (name, value))

    def remove(self, name):
        self.command("remove %s" % name)

    def restore(self):
        self.command("restore")

    def status(self):
        return json.loads(self.command("status"))

    @staticmethod
    def truth(path=None):
        path = path or os.environ.get("ACCELCAL_EMU_TRUTH")
        if not path:
            raise EmuError("ACCELCAL_EMU_TRUTH is not set: run under tests/emulator/emulated-mpu6050")
        with open(path) as f:
            return json.load(f)
