# SPDX-License-Identifier: LGPL-2.1-or-later
"""accelcald's metrics as a dashboard sees them: a real accelcald on the
emulated MPU6050 writes accelcal.prom, Debian's prometheus-node-exporter
serves it from its textfile collector on the loopback, and what its /metrics
says follows the daemon: calibrated, the calibration's id and age, the
temperature, the clients, the sensor unplugged.  Then the directories an
unprivileged user could offer instead (a symbolic link, a read-only one,
another user's): refused, said clearly, and the daemon serves on.
Runs under tests/emulator/emulated-mpu6050, as root, in its mount namespace."""

import contextlib
import json
import os
import re
import shutil
import socket
import subprocess
import sys
import tempfile
import urllib.request

import pytest

HERE = os.path.dirname(os.path.realpath(__file__))
sys.dont_write_bytecode = True
sys.path.insert(0, os.path.join(HERE, "..", "cli"))

import harness  # noqa: E402

PROM = "accelcal.prom"


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextlib.contextmanager
def node_exporter(directory):
    port = free_port()
    log = tempfile.TemporaryFile()
    process = subprocess.Popen(
        ["prometheus-node-exporter", f"--web.listen-address=127.0.0.1:{port}",
         "--collector.disable-defaults", "--collector.textfile",
         "--collector.textfile.directory=" + directory],
        stdout=log, stderr=log)
    url = f"http://127.0.0.1:{port}/metrics"

    def scrape():
        try:
            with urllib.request.urlopen(url, timeout=5) as reply:
                return reply.read().decode()
        except OSError:
            assert process.poll() is None, "node exporter exited"
            return None

    try:
        harness.wait_for(scrape, 30, "node exporter to serve " + url)
        yield scrape
    finally:
        process.terminate()
        process.wait(timeout=10)
        log.close()


def samples(text):
    """{'name{labels}': value} of the accelcal_ and node_textfile samples."""
    found = {}
    for line in text.splitlines():
        if line.startswith("accelcal_") or line.startswith("node_textfile_"):
            key, value = line.rsplit(" ", 1)
            found[key] = float(value)
    return found


def until(scrape, predicate, what, timeout=30):
    return harness.wait_for(lambda: (lambda s: s if s and predicate(samples(s)) else None)(
        scrape()), timeout, what)


@pytest.fixture(scope="module")
def setup():
    directory = harness.tempdir()
    metrics = os.path.join(directory, "metrics")
    os.mkdir(metrics, 0o755)
    bus = harness.PrivateBus(directory)
    truth = harness.truth()
    daemon = harness.Daemon(directory, bus, truth["gravity"])
    harness.emuctl("orient", 1, 1, 1)
    try:
        yield bus, daemon, truth, directory, metrics
    finally:
        daemon.stop()
        bus.stop()
        shutil.rmtree(directory, ignore_errors=True)


def restart(daemon, *args, config=""):
    daemon.stop()
    daemon.extra_args = list(args)
    with open(daemon.config, "w", encoding="utf-8") as f:
        f.write(config)
    daemon.start()


def test_node_exporter_serves_what_accelcald_writes(setup):
    bus, daemon, truth, _, metrics = setup
    restart(daemon, "--metrics-dir", metrics)
    harness.wait_for(lambda: os.path.exists(os.path.join(metrics, PROM)), 30, PROM)
    with open(os.path.join(metrics, PROM), encoding="utf-8") as f:
        text = f.read()
    # Prometheus's own linter: names, units, HELP, counters' _total.
    lint = subprocess.run(["promtool", "check", "metrics"], input=text, capture_output=True,
                          text=True, timeout=30)
    assert lint.returncode == 0, lint.stdout + lint.stderr + text

    with node_exporter(metrics) as scrape:
        # Streaming once the first samples flow: until then the state is
        # waiting-for-samples (issue 26), which a scrape may catch first.
        first = samples(until(scrape,
                              lambda s: s.get('accelcal_sensor_state{state="streaming"}') == 1,
                              "the metrics of a streaming sensor"))
        assert first['node_textfile_scrape_error'] == 0
        assert first["accelcal_calibrated"] == 0
        assert first['accelcal_sensor_state{state="streaming"}'] == 1
        assert first['accelcal_sensor_state{state="no-device"}'] == 0
        assert "accelcal_calibration_age_seconds" not in first
        assert first["accelcal_start_time_seconds"] > 1.7e9
        # The collector parsed the Prometheus text format as written: the
        # counters stay counters with our help (an OpenMetrics-style TYPE,
        # without _total, comes out untyped, "Metric read from ...").
        served = scrape()
        for counter in ("accelcal_samples_published_total", "accelcal_samples_dropped_total"):
            assert f"# TYPE {counter} counter\n" in served, served
            assert f"# HELP {counter} Readings " in served, served
        assert "Metric read from" not in served, served

        harness.calibrate(bus, truth, daemon=daemon)
        show = json.loads(harness.wizard(bus, "show", "--json").stdout)
        calibration_id = show["id"]
        now = samples(until(scrape, lambda s: s.get("accelcal_calibrated") == 1,
                            "the calibration in the metrics"))
        info = [k for k in now if k.startswith("accelcal_calibration_info{")]
        assert len(info) == 1 and info[0].startswith(
            f'accelcal_calibration_info{{id="{calibration_id}",method="'), now
        assert 0 <= now["accelcal_calibration_age_seconds"] < 600
        assert now["accelcal_recalibration_advised"] == 0
        assert now["accelcal_drift_bound_meters_per_second_squared"] == \
            pytest.approx(1e-3 * 9.80665)
        status = json.loads(harness.wizard(bus, "status", "--json").stdout)
        temperature = status["sensor"].get("temperature_c")
        if temperature is not None:
            assert now["accelcal_temperature_celsius"] == pytest.approx(temperature, abs=1)

        # A readings client is counted, and goes.
        with socket.socket(socket.AF_UNIX) as client:
            client.connect(daemon.socket_path)
            until(scrape, lambda s: s.get("accelcal_clients") == 1, "the client counted")
        until(scrape, lambda s: s.get("accelcal_clients") == 0, "the client gone")

        harness.emuctl("unplug")
        try:
            gone = samples(until(scrape, lambda s: s.get(
                'accelcal_sensor_state{state="no-device"}') == 1, "the sensor gone"))
            assert gone['accelcal_sensor_state{state="streaming"}'] == 0
            assert "accelcal_temperature_celsius" not in gone
        finally:
            harness.emuctl("plug")
        until(scrape, lambda s: s.get('accelcal_sensor_state{state="streaming"}') == 1,
              "the sensor back", timeout=60)

        # A clean stop removes the file: the board leaves the dashboard
        # rather than freeze in its last state.
        daemon.stop()
        assert not os.path.exists(os.path.join(metrics, PROM))
        after = samples(until(scrape, lambda s: "accelcal_calibrated" not in s,
                              "the metrics gone"))
        assert after['node_textfile_scrape_error'] == 0
        daemon.extra_args = []
        daemon.start()


def prom_samples(metrics):
    with open(os.path.join(metrics, PROM), encoding="utf-8") as f:
        return samples(f.read())


def test_restarts_are_counted_in_the_runtime_directory(setup):
    """accelcal_restarts_total: each start with metrics counts itself in
    $RUNTIME_DIRECTORY/starts (systemd's /run/accelcal, emptied at boot),
    so a restart moves the counter and the start time; a file that holds
    no count is counted from again, and said."""
    _, daemon, _, directory, metrics = setup
    runtime = os.path.join(directory, "run")
    os.mkdir(runtime, 0o755)
    os.environ["RUNTIME_DIRECTORY"] = runtime
    try:
        restart(daemon, "--metrics-dir", metrics)
        first = harness.wait_for(lambda: os.path.exists(os.path.join(metrics, PROM)) and
                                 prom_samples(metrics), 30, PROM)
        assert first["accelcal_restarts_total"] == 0, first
        with open(os.path.join(runtime, "starts"), encoding="utf-8") as f:
            assert f.read() == "1\n"

        with node_exporter(metrics) as scrape:
            restart(daemon, "--metrics-dir", metrics)
            again = samples(until(scrape, lambda s: s.get("accelcal_restarts_total") == 1,
                                  "the restart counted"))
            assert again["accelcal_start_time_seconds"] > first["accelcal_start_time_seconds"]
            assert "# TYPE accelcal_restarts_total counter\n" in scrape()

            with open(os.path.join(runtime, "starts"), "w", encoding="utf-8") as f:
                f.write("not a number\n")
            restart(daemon, "--metrics-dir", metrics)
            until(scrape, lambda s: s.get("accelcal_restarts_total") == 0,
                  "a count started again")
            assert f"{runtime}/starts holds no count: counting from this start" in \
                daemon.read_log()

            # A reboot empties /run: the count starts again from the first start.
            os.unlink(os.path.join(runtime, "starts"))
            restart(daemon, "--metrics-dir", metrics)
            until(scrape, lambda s: s.get("accelcal_restarts_total") == 0 and
                  s["accelcal_start_time_seconds"] > again["accelcal_start_time_seconds"],
                  "the count after a reboot")

        # No runtime directory (accelcald run by hand): not counted, left out.
        del os.environ["RUNTIME_DIRECTORY"]
        restart(daemon, "--metrics-dir", metrics)
        plain = harness.wait_for(lambda: os.path.exists(os.path.join(metrics, PROM)) and
                                 prom_samples(metrics), 30, PROM)
        assert "accelcal_restarts_total" not in plain, plain
    finally:
        os.environ.pop("RUNTIME_DIRECTORY", None)
        restart(daemon)


def unharmed(bus, daemon, message):
    """The daemon refused the directory with `message` and serves on."""
    harness.wait_for(lambda: message in daemon.read_log(), 30, "the error: " + message)
    assert re.search(r"Metrics not written: .*accelcald goes on without them", daemon.read_log())
    status = harness.wizard(bus, "status", "--json")
    assert status.returncode == 0, status.stderr
    assert json.loads(status.stdout)["sensor"]["state"] == "streaming"
    with socket.socket(socket.AF_UNIX) as client:
        client.connect(daemon.socket_path)
        assert b'"class":"HELLO"' in client.recv(4096)


def test_a_symbolic_link_is_refused(setup):
    bus, daemon, _, directory, _ = setup
    target = os.path.join(directory, "elsewhere")
    os.mkdir(target)
    link = os.path.join(directory, "link")
    os.symlink(target, link)
    restart(daemon, "--metrics-dir", link)
    unharmed(bus, daemon, f"{link} is a symbolic link: refusing to write metrics there")
    assert os.listdir(target) == []


def test_a_read_only_directory_fails_clearly_from_the_config_file(setup):
    bus, daemon, _, directory, _ = setup
    readonly = os.path.join(directory, "readonly")
    os.mkdir(readonly)
    # Root writes anywhere a mode allows nothing; a read-only mount stops it.
    subprocess.run(["mount", "--bind", readonly, readonly], check=True)
    subprocess.run(["mount", "-o", "remount,ro,bind", readonly], check=True)
    try:
        restart(daemon, config=f"[accelcald]\nmetrics-dir = {readonly}\n")
        unharmed(bus, daemon, f"Failed to create a metrics file in {readonly}: "
                              "Read-only file system")
    finally:
        daemon.stop()
        subprocess.run(["umount", readonly], check=True)
        restart(daemon)


def test_another_users_directory_is_refused(setup):
    bus, daemon, _, directory, _ = setup
    theirs = os.path.join(directory, "theirs")
    os.mkdir(theirs, 0o755)
    os.chown(theirs, 65534, 65534)
    restart(daemon, "--metrics-dir", theirs)
    unharmed(bus, daemon, f"{theirs} belongs to uid 65534, neither to accelcald")
    assert os.listdir(theirs) == []
