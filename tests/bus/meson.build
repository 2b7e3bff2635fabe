# The D-Bus face.  'unit': Start's option validation, the Sensor and Wizard
# property tables.  'integration': the
# real accelcald on a private dbus-daemon against the emulated MPU6050,
# driven over D-Bus by pytest (python3-dbus) while the test moves the board.
bus_unit_tests = executable('bus-unit-tests', 'start_options_test.cpp',
    'sensor_properties_test.cpp', 'wizard_properties_test.cpp',
    dependencies: [bus_dep, gtest_dep])
test('bus-unit', bus_unit_tests, suite: 'unit', protocol: 'gtest')

bus_test_env = environment(pytest_env + {
    'ACCELCALD': accelcald.full_path(),
    'ACCELCAL_INTROSPECTION_XML': meson.project_source_root() / 'conf' / 'io.accelcal.Calibrator1.xml',
    'ACCELCAL_EMULATOR_DIR': meson.project_source_root() / 'tests' / 'emulator',
})
# The drift watch (bus-drift) also runs calib-wizard status.
bus_drift_env = bus_test_env
bus_drift_env.set('CALIB_WIZARD', calib_wizard.full_path())
bus_test_env.prepend('PYTHONPATH', pytest_shard_dir)
bus_drift_env.prepend('PYTHONPATH', pytest_shard_dir)
# Each: [name, script, timeout, priority (0 is meson's default), shards
# (tests/meson.build)].
foreach t : [
    ['bus-dbus-api', 'test_dbus_api.py', 300, 0, 1],
    ['bus-polkit', 'test_polkit.py', 120, 0, 1],
    ['bus-calibration', 'test_calibration.py', 600, 40, 2],
    # The gyro's bias from the still poses (issue 24).
    ['bus-gyro-bias', 'test_gyro_bias.py', 300, 0, 1],
    # ... and refined in use from natural rests (issue 24, item 3).
    ['bus-gyro-bias-refinement', 'test_gyro_bias_refinement.py', 300, 0, 1],
    # ... and its scale and misalignment from the turns between the poses (item 4).
    ['bus-gyro-scale', 'test_gyro_scale.py', 300, 0, 1],
    # The drift watch: calibrated through the wizard, an offset jump scripted
    # on the emulator, RecalibrationAdvised and calib-wizard status.
    ['bus-drift', 'test_drift.py', 300, 20, 1],
    ['bus-hardware-offsets', 'test_hardware_offsets.py', 300, 0, 1],
    ['bus-idle', 'test_idle.py', 300, 0, 1],
    ['bus-history', 'test_history.py', 300, 0, 1],
    # refine-offset's new calibrations are history entries, never an overwrite.
    ['bus-refinement-history', 'test_refinement_history.py', 300, 0, 1],
]
    drift = t[0] == 'bus-drift'
    foreach shard : pytest_shards[t[4].to_string()]
        test(t[0] + shard[0], emulated_mpu6050,
            args: ['--'] + system_pytest + shard[1] + [files(t[1])],
            env: drift ? bus_drift_env : bus_test_env,
            depends: drift ? [accelcald, calib_wizard] : accelcald,
            priority: t[3], suite: 'integration', timeout: t[2])
    endforeach
endforeach

# The gyro's bias against temperature (issue 24, item 3): an emulated gyro
# whose bias moves by 0.05, -0.04 and 0.08 deg/s per degC, so that 15 degC
# of warming moves it by 10 to 20 counts.
test('bus-gyro-thermal', emulated_mpu6050,
    args: ['--gyro-temp-coef', '0.05,-0.04,0.08', '--'] + system_pytest
        + [files('test_gyro_thermal.py')],
    env: bus_test_env, depends: accelcald, suite: 'integration', timeout: 300)
