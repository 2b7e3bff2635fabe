# SPDX-License-Identifier: LGPL-2.1-or-later
"""calib-wizard report as people look at it: an emulated calibration (the
wizard run against accelcald on the emulated MPU6050, its capture kept),
checked on the capture, drawn offline and from the daemon, and rendered by
headless Chromium (Debian's) to PNG.  The picture is not blank, each plot
has its elements (one bar per pose, one point per orientation used and
checked, one bar per axis of the gyro's bias) and the palette's colours
are on the pixels.  The offline report also reads accelcald's own store
file, with the history beside it and a gyro bias in it.  ACCELCAL_REPORT_PNG
names a file to keep the offline picture in (docs/report.png is made so)."""

import json
import os
import shutil
import struct
import subprocess
import tempfile
import time
import zlib

import pytest

import harness

BLUE, ORANGE, VERMILLION = (0x00, 0x72, 0xB2), (0xE6, 0x9F, 0x00), (0xD5, 0x5E, 0x00)
GREEN = (0x00, 0x9E, 0x73)
WIDTH, HEIGHT = 1000, 1200  # the page (views/report_document.cpp)
GYRO_PANEL = (80, 1010, 460, 1120)  # x0, y0, x1, y1 of the gyro's bars
DRIFT_PANEL = (80, 810, 460, 920)  # and of the drift watch's trail


def chromium_png(page, png):
    with tempfile.TemporaryDirectory() as profile:
        result = subprocess.run(
            ["/usr/bin/chromium", "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
             "--no-first-run", "--disable-background-networking", "--disable-component-update",
             "--disable-sync", "--disable-dev-shm-usage", "--user-data-dir=" + profile,
             f"--window-size={WIDTH},{HEIGHT}", "--screenshot=" + png, "file://" + page],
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
    assert (width, height) == (WIDTH, HEIGHT)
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


def region(image, box):
    x0, y0, x1, y1 = box
    return [image[y * WIDTH + x] for y in range(y0, y1) for x in range(x0, x1)]


def with_gyro(store_text, bias, stderr):
    """The daemon's store file as format /2 with a [gyro] section
    (store/gyro_calibration.h), as a calibration with the gyro's bias is."""
    kept, in_gyro = [], False
    for line in store_text.splitlines():
        if line.startswith("["):
            in_gyro = line.strip() == "[gyro]"
        if not in_gyro:
            kept.append(line)
    text = "\n".join(kept).replace("format = accelcal-calibration/1",
                                   "format = accelcal-calibration/2")
    assert "accelcal-calibration/2" in text
    return text + ("\n[gyro]\nbias = {} {} {}\nbias_stderr = {} {} {}\nposes = 9\n"
                   .format(*bias, *stderr))


def test_the_store_file_with_its_history_and_gyro_bias(calibrated):
    bus, directory, capture, _, _ = calibrated
    store = os.path.join(directory, "calibration.conf")  # the daemon's (harness.Daemon)
    out = os.path.join(directory, "store.svg")
    result = harness.wizard(bus, "report", "--calibration", store, "--capture", capture,
                            "--output", out)
    assert result.returncode == 0, result.stderr
    with open(out, encoding="utf-8") as f:
        svg = f.read()
    with open(capture, encoding="utf-8") as f:
        poses = len(json.load(f)["poses"])
    assert svg.count('class="bar bar-after"') == poses
    history = json.loads(harness.wizard(bus, "history", "--json").stdout)["history"]
    current = [e for e in history if e.get("current")][0]
    assert f"calibration {current['id']}" in svg and "from calibration.conf" in svg
    for entry in history:
        assert entry["id"] in svg, entry["id"]
    assert svg.count('class="history current"') == 1
    assert "leave-one-out RMS" in svg, "the store's own figures (loo_rms)"
    with open(store, encoding="utf-8") as f:
        stored = f.read()
    if "[gyro]" in stored:  # a calibration that measured the gyro's bias keeps it
        assert svg.count('class="bar bar-gyro"') == 3 and "still poses" in svg
    else:
        assert "No gyro bias" in svg and 'class="bar bar-gyro"' not in svg

    # A copy with the gyro's bias (rad/s): three bars, in deg/s, drawn.
    gyro_dir = os.path.join(directory, "gyro")
    os.mkdir(gyro_dir)
    with open(store, encoding="utf-8") as f:
        text = with_gyro(f.read(), (0.0261, -0.0402, 0.0139), (4e-05, 3e-05, 5e-05))
    gyro_store = os.path.join(gyro_dir, "calibration.conf")
    with open(gyro_store, "w", encoding="utf-8") as f:
        f.write(text)
    page = os.path.join(gyro_dir, "report.html")
    result = harness.wizard(bus, "report", "--calibration", gyro_store, "--output", page)
    assert result.returncode == 0, result.stderr
    assert "gyro bias" in result.stdout
    with open(page, encoding="utf-8") as f:
        html = f.read()
    assert html.count('class="bar bar-gyro"') == 3
    assert "bias (\u00b0/s)" in html and "Gyro bias: zero-rate output per axis" in html
    for value in (">+1.50<", ">-2.30<", ">+0.80<"):  # 0.0261, -0.0402, 0.0139 rad/s
        assert value in html, value
    assert "from the calibration, 9 still poses" in html
    assert "No history" in html, "no history files beside the copy"
    png = os.path.join(gyro_dir, "report.png")
    chromium_png(page, png)
    _, _, image = pixels(png)
    panel = region(image, GYRO_PANEL)
    for name, colour in (("blue", BLUE), ("vermillion", VERMILLION), ("green", GREEN)):
        found = sum(1 for p in panel if near(p, colour))
        assert found >= 150, f"{found} {name} pixels of the gyro's bars"


def test_the_daemons_gyro_bias_is_drawn_as_the_bus_says(calibrated):
    """From accelcald: its Sensor.GyroBias where it has one (and a source
    other than none), the panel's note otherwise."""
    bus, directory, _, _, _ = calibrated
    out = os.path.join(directory, "daemon-gyro.svg")

    def sensor(name):
        proc = subprocess.run(
            ["busctl", "--address=" + bus.address, "--json=short", "get-property",
             "io.accelcal.Calibrator1", "/io/accelcal/Calibrator1",
             "io.accelcal.Calibrator1.Sensor", name],
            capture_output=True, text=True, timeout=30)
        return json.loads(proc.stdout)["data"] if proc.returncode == 0 else None

    # The estimate may move with a rest that ends meanwhile: the bus read
    # before and after the report must agree.
    for _ in range(5):
        before = (sensor("GyroBiasSource"), sensor("GyroBias"))
        result = harness.wizard(bus, "report", "--output", out)
        assert result.returncode == 0, result.stderr
        if (sensor("GyroBiasSource"), sensor("GyroBias")) == before:
            break
    source, bias = before
    with open(out, encoding="utf-8") as f:
        svg = f.read()
    if source in (None, "none"):
        assert "No gyro bias" in svg and 'class="bar bar-gyro"' not in svg
    else:
        assert svg.count('class="bar bar-gyro"') == 3, svg
        for value in bias:
            assert f"{value:+.5f}" in svg, (value, bias)
        print(f"the daemon's gyro bias, {source}: {bias}")


def test_a_bad_store_file_is_one_clear_line(calibrated):
    bus, directory, _, _, _ = calibrated
    out = os.path.join(directory, "bad.svg")
    store = os.path.join(directory, "calibration.conf")
    with open(store, encoding="utf-8") as f:
        good = f.read()
    cases = {
        "junk.conf": "\x1b[31mnot a calibration\n",
        "broken.conf": good.replace("O = ", "O = 1 2 \x1b[2J"),
        "huge.conf": "[calibration]\n",  # made larger than any input is read (64 MiB)
    }
    for name, text in cases.items():
        path = os.path.join(directory, name)
        with open(path, "w", encoding="utf-8") as f:
            f.write(text)
        if name == "huge.conf":
            os.truncate(path, 64 * 2**20 + 1)
        result = harness.wizard(bus, "report", "--calibration", path, "--output", out,
                                timeout=60)
        assert result.returncode == 8, (name, result.returncode, result.stderr)
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("calib-wizard: " + path), (name, lines)
        assert "\x1b" not in result.stderr and "Traceback" not in result.stderr
        os.unlink(path)
    # A hostile id in a store file (and so in its history) is escaped in the picture.
    hostile_dir = os.path.join(directory, "hostile-store")
    os.mkdir(hostile_dir)
    lines = [("id = <script>alert(1)</script>" if line.startswith("id = ") else line)
             for line in good.splitlines()]
    hostile = os.path.join(hostile_dir, "calibration.conf")
    with open(hostile, "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")
    result = harness.wizard(bus, "report", "--calibration", hostile, "--output", out)
    assert result.returncode == 0, result.stderr  # an id is opaque text to the store
    with open(out, encoding="utf-8") as f:
        picture = f.read()
    assert "<script" not in picture and "&lt;script&gt;alert(1)&lt;/script&gt;" in picture


def test_the_drift_watch_over_time_from_the_daemon(calibrated):
    """Rests in three orientations make the drift watch's trail
    (Sensor.DriftHistory); the report from accelcald draws one point per
    point of it, against the bound."""
    bus, directory, _, _, _ = calibrated

    def trail():
        proc = subprocess.run(
            ["busctl", "--address=" + bus.address, "--json=short", "call",
             "io.accelcal.Calibrator1", "/io/accelcal/Calibrator1",
             "io.accelcal.Calibrator1.Sensor", "DriftHistory"],
            capture_output=True, text=True, timeout=30)
        assert proc.returncode == 0, proc.stderr
        return json.loads(proc.stdout)["data"][0]

    for face in ((1, 0, 0), (0, 1, 0), (0, 0, 1)):
        harness.emuctl("orient", *face)
        time.sleep(3.5)  # a rest counts from 2 s of stillness
    harness.emuctl("shake", 3.0)  # picked up: the last rest ends
    time.sleep(1)
    harness.emuctl("still")
    harness.emuctl("orient", 1, 1, 1)
    points = harness.wait_for(lambda: (lambda p: p if len(p) >= 2 else None)(trail()), 30,
                              "two points of the drift watch's trail")
    out = os.path.join(directory, "drift.html")
    for _ in range(5):  # a rest that ends meanwhile adds a point: read it again
        points = trail()
        result = harness.wizard(bus, "report", "--output", out)
        assert result.returncode == 0, result.stderr
        if trail() == points:
            break
    with open(out, encoding="utf-8") as f:
        svg = f.read()
    assert "Drift watch over time" in svg and "bound 1.00 mg" in svg, svg
    assert svg.count('class="drift-point"') == len(points), (points, svg)
    assert svg.count('class="drift-trail"') == 1
    for at_us, mg in points:
        assert f"{mg:.3f} mg</title>" in svg, (mg, points)
    print(f"the drift watch's trail: {points}")
    png = os.path.join(directory, "drift.png")
    chromium_png(out, png)
    _, _, image = pixels(png)
    drawn = sum(1 for p in region(image, DRIFT_PANEL) if near(p, BLUE))
    assert drawn >= 100, f"{drawn} blue pixels of the trail"
    if os.environ.get("ACCELCAL_REPORT_DRIFT_PNG"):
        shutil.copy(png, os.environ["ACCELCAL_REPORT_DRIFT_PNG"])
