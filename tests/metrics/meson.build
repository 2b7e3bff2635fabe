# accelcald's metrics (daemon/metrics): the text format, the atomic file in
# real directories (and the directories an attacker would offer), the
# exporter on a real sd-event loop; then the real prometheus-node-exporter
# reading what a real accelcald on the emulated MPU6050 writes, and the
# example alert rules checked by promtool.
metrics_unit_tests = executable('metrics-unit-tests',
    'metrics_exporter_test.cpp',
    'metrics_file_test.cpp',
    'metrics_text_test.cpp',
    'start_count_test.cpp',
    dependencies: [metrics_dep, gtest_dep])
test('metrics-unit', metrics_unit_tests, suite: 'unit')

metrics_env = environment(pytest_env + {
    'ACCELCALD': accelcald.full_path(),
    'CALIB_WIZARD': calib_wizard.full_path(),
    'ACCELCAL_SOURCE_ROOT': meson.project_source_root(),
})
test('metrics-alert-rules', python3,
    args: pytest_args + [files('test_alert_rules.py')],
    env: metrics_env, suite: 'unit', timeout: 60)
test('metrics-node-exporter', emulated_mpu6050,
    args: ['--'] + [python3.full_path()] + pytest_args + ['-s', files('test_node_exporter.py')],
    env: metrics_env, depends: [accelcald, calib_wizard],
    suite: 'integration', timeout: 300)
