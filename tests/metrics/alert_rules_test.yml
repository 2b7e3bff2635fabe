# promtool test rules: docs/accelcal-alerts.yml fires when it should, and not
# before.  Series are one sample a minute.
rule_files:
  - accelcal-alerts.yml
evaluation_interval: 1m
tests:
  - interval: 1m
    input_series:
      - series: 'accelcal_recalibration_advised{instance="board-1"}'
        values: '0 1x1500'
      - series: 'accelcal_recalibration_advised{instance="board-2"}'
        values: '0x1500'
      - series: 'accelcal_sensor_state{instance="board-1",state="no-device"}'
        values: '0x5 1x20'
      - series: 'accelcal_sensor_state{instance="board-2",state="no-device"}'
        values: '0x25'
    alert_rule_test:
      - eval_time: 23h
        alertname: AccelcalRecalibrationAdvised
      - eval_time: 1441m
        alertname: AccelcalRecalibrationAdvised
        exp_alerts:
          - exp_labels:
              severity: warning
              instance: board-1
            exp_annotations:
              summary: "board-1: recalibrate the accelerometer"
              description: "accelcald has advised recalibration for a day: the drift watch sees |a| - g beyond drift-bound. Run `calib-wizard run` on the board."
      - eval_time: 10m
        alertname: AccelcalSensorGone
      - eval_time: 16m
        alertname: AccelcalSensorGone
        exp_alerts:
          - exp_labels:
              severity: critical
              instance: board-1
              state: no-device
            exp_annotations:
              summary: "board-1: accelerometer no-device"
              description: "accelcald reports the sensor as no-device for 10 minutes: check the wiring and `journalctl -u accelcald`."
  - interval: 1m
    input_series:
      - series: 'node_textfile_mtime_seconds{instance="board-1",file="accelcal.prom"}'
        values: '0x20'
    alert_rule_test:
      - eval_time: 9m
        alertname: AccelcalMetricsStale
      - eval_time: 11m
        alertname: AccelcalMetricsStale
        exp_alerts:
          - exp_labels:
              severity: critical
              instance: board-1
              file: accelcal.prom
            exp_annotations:
              summary: "board-1: accelcald's metrics are stale"
              description: "accelcal.prom was last written 11m 0s ago."
  - interval: 1m
    input_series:
      - series: 'accelcal_restarts_total{instance="board-1"}'
        values: '0 0 1 2 3x60'
      - series: 'accelcal_restarts_total{instance="board-2"}'
        values: '0 1 2x60'
    alert_rule_test:
      - eval_time: 3m
        alertname: AccelcalRestarting
      - eval_time: 5m
        alertname: AccelcalRestarting
        exp_alerts:
          - exp_labels:
              severity: warning
              instance: board-1
            exp_annotations:
              summary: "board-1: accelcald keeps restarting"
              description: "accelcald started 3 times in the last hour: see `journalctl -u accelcald` for why it stops."
