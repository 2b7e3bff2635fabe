# Example Prometheus alerting rules for accelcald's metrics (docs/metrics.md).
# Load with rule_files: in prometheus.yml; checked in CI by
# `promtool check rules` and exercised by `promtool test rules`
# (tests/metrics/).  Adjust the `for:` durations to your fleet.
groups:
  - name: accelcal
    rules:
      - alert: AccelcalRecalibrationAdvised
        # The drift watch has judged the calibration stale for a day: the
        # offset moved (temperature, age, a knock) beyond drift-bound.
        expr: accelcal_recalibration_advised == 1
        for: 1d
        labels:
          severity: warning
        annotations:
          summary: "{{ $labels.instance }}: recalibrate the accelerometer"
          description: >-
            accelcald has advised recalibration for a day: the drift watch
            sees |a| - g beyond drift-bound. Run `calib-wizard run` on the board.
      - alert: AccelcalSensorGone
        # No device, or a device that cannot be used, for 10 minutes.
        expr: accelcal_sensor_state{state=~"no-device|error"} == 1
        for: 10m
        labels:
          severity: critical
        annotations:
          summary: "{{ $labels.instance }}: accelerometer {{ $labels.state }}"
          description: >-
            accelcald reports the sensor as {{ $labels.state }} for 10 minutes:
            check the wiring and `journalctl -u accelcald`.
      - alert: AccelcalMetricsStale
        # accelcald removes its file when it stops cleanly; a file that is
        # not renewed means it died or hangs.
        expr: time() - node_textfile_mtime_seconds{file=~"(.*/)?accelcal\\.prom"} > 300
        for: 5m
        labels:
          severity: critical
        annotations:
          summary: "{{ $labels.instance }}: accelcald's metrics are stale"
          description: accelcal.prom was last written {{ $value | humanizeDuration }} ago.
      - alert: AccelcalRestarting
        # Three starts or more within the hour (accelcal_restarts_total
        # counts them since boot, also those between two scrapes): a crash
        # or watchdog loop, or a board that keeps rebooting its service.
        expr: increase(accelcal_restarts_total[1h]) >= 3
        labels:
          severity: warning
        annotations:
          summary: "{{ $labels.instance }}: accelcald keeps restarting"
          description: >-
            accelcald started {{ $value | printf "%.0f" }} times in the last hour:
            see `journalctl -u accelcald` for why it stops.
