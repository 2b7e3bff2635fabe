# SPDX-License-Identifier: LGPL-2.1-or-later
"""calib-wizard report as people look at it: an emulated calibration (the
wizard run against accelcald on the emulated MPU6050, its capture kept),
checked on the capture, drawn offline and from the daemon, and rendered by
headless Chromium (Debian's) to PNG.  The picture is not blank, each plot
has its elements (one bar per pose, one point per orientation used and
checked) and the palette's colours are on the pixels.  ACCELCAL_REPORT_PNG
names a file to keep the offline picture in (docs/report.png is made so)."""

import json
import os
import shutil
import struct
import subprocess
import tempfile
import zlib

import pytest

import harness

BLUE, ORANGE, VERMILLION = (0x00, 0x72, 0xB2), (0xE6, 0x9F, 0x00), (0xD5, 0x5E, 0x00)


def chromium_png(page, png):
    with tempfile.TemporaryDirectory() as profile:
        result = subprocess.run(
            ["/usr/bin/chromium", "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
             "--no-first-run", "--disable-background-networking", "--disable-component-update",
             "--disable-sync", "--disable-dev-shm-usage", "--user-data-dir=" + profile,
             "--window-size=1000,1010", "--screenshot=" + png, "file://" + page],
            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0 and os.path.exists(png), result.stderr


def pixels(path):
    """(width, height, [(r, g, b), ...]) of an 8-bit RGB or RGBA PNG."""
    with open(path, "rb") as f:
        data = f.read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, header = 8, b"", None
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        chunk = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", chunk)
        elif kind == b"IDAT":
            idat += chunk
        pos += 12 + length
    width, height, depth, colour, _, _, interlace = header
    assert depth == 8 and colour in (2, 6) and interlace == 0, header
    channels = 3 if colour == 2 else 4
    raw, stride, out, previous = zlib.decompress(idat), width * channels, [], bytearray(
        width * channels)
    for y in range(height):
        kind = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - channels] if i >= channels else 0
            b, c = previous[i], previous[i - channels] if i >= channels else 0
            if kind == 1:
                line[i] = (line[i] + a) & 0xFF
            elif kind == 2:
                line[i] = (line[i] + b) & 0xFF
            elif kind == 3:
                line[i] = (line[i] + (a + b) // 2) & 0xFF
            elif kind == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 0xFF
        out.extend(tuple(line[i:i + 3]) for i in range(0, stride, channels))
        previous = line
    return width, height, out


def near(colour, target, tolerance=12):
    return all(abs(a - b) <= tolerance for a, b in zip(colour, target))


@pytest.fixture(scope="module")
def calibrated():
    with harness.daemon_on_private_bus() as (bus, daemon, truth, directory):
        capture = os.path.join(directory, "capture.json")
        # Twelve poses: the fit then has a leave-one-out figure to draw.
        harness.calibrate(bus, truth, "--poses", "12", "--export", capture, daemon=daemon)
        # The calibration in use with its fit's figures: history's entry.
        history = harness.wizard(bus, "history", "--json")
        assert history.returncode == 0, history.stderr
        current = [e for e in json.loads(history.stdout)["history"] if e.get("current")]
        assert len(current) == 1, history.stdout
        calibration = os.path.join(directory, "calibration.json")
        with open(calibration, "w", encoding="utf-8") as f:
            json.dump(current[0], f)
        check = harness.wizard(bus, "check", capture, "--calibration", calibration, "--json")
        assert check.returncode == 0, check.stdout + check.stderr
        checked = os.path.join(directory, "check.json")
        with open(checked, "w", encoding="utf-8") as f:
            f.write(check.stdout)
        yield bus, directory, capture, checked, json.loads(check.stdout)


def test_offline_report_renders_with_every_element(calibrated):
    _, directory, capture, checked, check = calibrated
    page = os.path.join(directory, "report.html")
    calibration = os.path.join(directory, "calibration.json")
    result = harness.wizard(calibrated[0], "report", "--calibration", calibration,
                            "--capture", capture, "--check", checked, "--output", page)
    assert result.returncode == 0, result.stderr
    with open(page, encoding="utf-8") as f:
        html = f.read()
    with open(capture, encoding="utf-8") as f:
        poses = len(json.load(f)["poses"])
    assert poses >= 9
    assert html.count('class="bar bar-before"') == poses
    assert html.count('class="bar bar-after"') == poses
    assert html.count('class="point-used"') == poses
    assert html.count('class="point-checked"') == len(check["orientations"]) > 0
    assert "leave-one-out RMS" in html and "check RMS" in html
    assert "<script" not in html and "http://" not in html.replace(
        'xmlns="http://www.w3.org/2000/svg"', "")

    png = os.path.join(directory, "report.png")
    chromium_png(page, png)
    width, height, image = pixels(png)
    assert (width, height) == (1000, 1010)
    white = sum(1 for p in image if p == (255, 255, 255))
    assert white < 0.97 * len(image), "the picture is blank"
    # The used orientations' circles, the checked ones' triangles and the
    # hatched bars before calibration are on the pixels in their colours.
    for name, colour, least in (("blue", BLUE, 100), ("orange", ORANGE, 100),
                                ("vermillion", VERMILLION, 500)):
        found = sum(1 for p in image if near(p, colour))
        assert found >= least, f"{found} {name} pixels"
    keep = os.environ.get("ACCELCAL_REPORT_PNG")
    if keep:
        shutil.copy(png, keep)


def test_report_from_the_daemon_has_its_history_and_drift(calibrated):
    bus, directory, capture, _, _ = calibrated
    picture = os.path.join(directory, "daemon.svg")
    result = harness.wizard(bus, "report", "--capture", capture, "--output", picture)
    assert result.returncode == 0, result.stderr
    with open(picture, encoding="utf-8") as f:
        svg = f.read()
    history = json.loads(harness.wizard(bus, "history", "--json").stdout)["history"]
    assert history
    for entry in history:
        assert entry["id"] in svg
    assert svg.count('class="history current"') == 1
    assert "from accelcald (the calibration in use)" in svg
    assert "leave-one-out RMS" in svg
    png = os.path.join(directory, "daemon.png")
    chromium_png(picture, png)
    _, _, image = pixels(png)
    assert sum(1 for p in image if near(p, BLUE)) >= 100


def test_a_hostile_file_is_refused_or_escaped(calibrated):
    bus, directory, capture, checked, _ = calibrated
    with open(checked, encoding="utf-8") as f:
        doc = json.load(f)
    doc["orientations"][0]["label"] = "<script>alert(1)</script>"
    hostile = os.path.join(directory, "hostile.json")
    with open(hostile, "w", encoding="utf-8") as f:
        json.dump(doc, f)
    out = os.path.join(directory, "hostile.svg")
    result = harness.wizard(bus, "report", "--calibration", hostile, "--output", out)
    assert result.returncode == 0, result.stderr
    with open(out, encoding="utf-8") as f:
        assert "<script" not in f.read()
    fifo = os.path.join(directory, "fifo")
    os.mkfifo(fifo)
    for args in (["--calibration", fifo], ["--calibration", checked, "--capture", fifo],
                 ["--calibration", checked, "--thermal", fifo]):
        blocked = harness.wizard(bus, "report", *args, "--output", out, timeout=20)
        assert blocked.returncode == 8 and "regular file" in blocked.stderr, blocked.stderr
    wrong = harness.wizard(bus, "report", "--calibration", checked, "--output", out + ".png")
    assert wrong.returncode == 2 and ".svg or an .html" in wrong.stderr
