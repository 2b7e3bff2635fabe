# The D-Bus face.  'unit': Start's option validation.  'integration': the
# real accelcald on a private dbus-daemon against the emulated MPU6050,
# driven over D-Bus by pytest (python3-dbus) while the test moves the board.
bus_unit_tests = executable('bus-unit-tests', 'start_options_test.cpp',
    dependencies: [bus_dep, gtest_dep])
test('bus-start-options', bus_unit_tests, suite: 'unit')

bus_test_env = environment({
    'PYTHONDONTWRITEBYTECODE': '1',
    'ACCELCALD': accelcald.full_path(),
    'ACCELCAL_INTROSPECTION_XML': meson.project_source_root() / 'conf' / 'io.accelcal.Calibrator1.xml',
    'ACCELCAL_EMULATOR_DIR': meson.project_source_root() / 'tests' / 'emulator',
})
# Debian's interpreter: python3-dbus and python3-gi are installed for it,
# whatever other python3 comes first on PATH.
bus_python = find_program('/usr/bin/python3', 'python3')
bus_pytest = [bus_python.full_path(), '-m', 'pytest', '-q', '-p', 'no:cacheprovider']
test('bus-dbus-api', emulated_mpu6050,
    args: ['--'] + bus_pytest + [files('test_dbus_api.py')],
    env: bus_test_env, depends: accelcald,
    suite: 'integration', timeout: 300)
test('bus-polkit', emulated_mpu6050,
    args: ['--'] + bus_pytest + [files('test_polkit.py')],
    env: bus_test_env, depends: accelcald,
    suite: 'integration', timeout: 120)
test('bus-calibration', emulated_mpu6050,
    args: ['--'] + bus_pytest + [files('test_calibration.py')],
    env: bus_test_env, depends: accelcald,
    priority: 40, suite: 'integration', timeout: 600)
# The drift watch: calibrated through the wizard, an offset jump scripted on
# the emulator, RecalibrationAdvised and calib-wizard status.
bus_drift_env = bus_test_env
bus_drift_env.set('CALIB_WIZARD', calib_wizard.full_path())
test('bus-drift', emulated_mpu6050,
    args: ['--'] + bus_pytest + [files('test_drift.py')],
    env: bus_drift_env, depends: [accelcald, calib_wizard],
    priority: 20, suite: 'integration', timeout: 300)
test('bus-hardware-offsets', emulated_mpu6050,
    args: ['--'] + bus_pytest + [files('test_hardware_offsets.py')],
    env: bus_test_env, depends: accelcald,
    suite: 'integration', timeout: 300)
test('bus-idle', emulated_mpu6050,
    args: ['--'] + bus_pytest + [files('test_idle.py')],
    env: bus_test_env, depends: accelcald,
    suite: 'integration', timeout: 300)
test('bus-history', emulated_mpu6050,
    args: ['--'] + bus_pytest + [files('test_history.py')],
    env: bus_test_env, depends: accelcald,
    suite: 'integration', timeout: 300)
# refine-offset's new calibrations are history entries, never an overwrite.
test('bus-refinement-history', emulated_mpu6050,
    args: ['--'] + bus_pytest + [files('test_refinement_history.py')],
    env: bus_test_env, depends: accelcald,
    suite: 'integration', timeout: 300)
