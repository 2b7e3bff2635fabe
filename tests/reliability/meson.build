# Reliability under faults and hostile callers (issue 9; docs/reliability.md).
# Every test here runs the real accelcald on the emulated MPU6050 with a
# private dbus-daemon and tries to break a guarantee: SIGKILL around Save,
# the device vanishing, a saturated or frozen sensor, a full or read-only
# store, a broken config on SIGHUP, an unprivileged caller on a bus with the
# project's own system-bus policy.  Root is needed (mount namespaces, other
# uids), as for the rest of the integration suite.

# The daemon's own store parser and validator as a command: the tests judge
# the file with exactly what accelcald accepts at start.
store_check = executable('store-check', 'store_check.cpp',
    dependencies: [store_dep, json_dep])

rel_python = find_program('/usr/bin/python3', 'python3')
rel_pytest = [rel_python.full_path(), '-m', 'pytest', '-q', '-p', 'no:cacheprovider']
rel_env = environment({
    'PYTHONDONTWRITEBYTECODE': '1',
    'ACCELCALD': accelcald.full_path(),
    'ACCELCAL_STORE_CHECK': store_check.full_path(),
    'ACCELCAL_EMULATOR_DIR': meson.project_source_root() / 'tests' / 'emulator',
    'ACCELCAL_BUS_TESTS_DIR': meson.project_source_root() / 'tests' / 'bus',
    'ACCELCAL_DBUS_POLICY': meson.project_source_root() / 'conf' / 'io.accelcal.Calibrator1.conf',
})
# The CI run: a few dozen kills (RELIABILITY_CRASH_ITERATIONS overrides;
# scripts/crash-save-run.sh does the recorded >= 1000).
test('reliability-crash-save', emulated_mpu6050,
    args: ['--'] + rel_pytest + [files('test_crash_save.py')],
    env: rel_env, depends: [accelcald, store_check],
    suite: 'integration', timeout: 300)
test('reliability-faults', emulated_mpu6050,
    args: ['--'] + rel_pytest + [files('test_faults.py')],
    env: rel_env, depends: [accelcald, store_check],
    priority: 50, suite: 'integration', timeout: 600)
# Issue 15: a FIFO, link, directory or huge file in place of the store or
# config; the split of the sensor's rights between accelcald and the
# readers' group accelcal.
test('reliability-files', emulated_mpu6050,
    args: ['--'] + rel_pytest + [files('test_files.py')],
    env: rel_env, depends: [accelcald],
    suite: 'integration', timeout: 300)
test('reliability-privileges', emulated_mpu6050,
    args: ['--'] + rel_pytest + [files('test_privileges.py')],
    env: rel_env, depends: [accelcald, store_check],
    suite: 'integration', timeout: 300)
test('reliability-security', emulated_mpu6050,
    args: ['--'] + rel_pytest + [files('test_security.py')],
    env: rel_env, depends: [accelcald],
    suite: 'integration', timeout: 300)
