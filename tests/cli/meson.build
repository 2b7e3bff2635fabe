# calib-wizard: unit tests of its parsing and rendering, the offline fit on
# simulated captures, and the whole program against accelcald on the emulated
# MPU6050 over a private bus (the interactive run in a real terminal, tmux).
cli_unit_tests = executable('cli-unit-tests',
    'calibration_export_test.cpp',
    'gravity_choice_test.cpp',
    'options_test.cpp',
    'pose_drawing_test.cpp',
    'run_screen_test.cpp',
    'status_test.cpp',
    'summary_test.cpp',
    dependencies: [cli_dep, gtest_dep])
test('cli-unit', cli_unit_tests, suite: 'unit')
cli_thermal_unit_tests = executable('cli-thermal-unit-tests', 'thermal_test.cpp',
    dependencies: [cli_dep, gtest_dep])
test('cli-thermal-unit', cli_thermal_unit_tests, suite: 'unit')

cli_env = environment({
    'PYTHONDONTWRITEBYTECODE': '1',
    'CALIB_WIZARD': calib_wizard.full_path(),
})
if meson.is_cross_build()
    # python3 is native, so meson does not set MESON_EXE_WRAPPER for these.
    cli_env.set('MESON_EXE_WRAPPER', meson.get_external_property('exe_wrapper_command', ''))
endif
# test() takes no program objects in args: the interpreter as a path.
cli_pytest_args = ['-m', 'pytest', '-q', '-p', 'no:cacheprovider']
cli_pytest = [python3.full_path()] + cli_pytest_args
test('cli-fit-offline', python3,
    args: cli_pytest_args + [files('test_fit_offline.py')],
    env: cli_env, depends: calib_wizard, suite: 'unit', timeout: 120)

# Public recordings (../shared/data/real): their own suite, like capture-real-data.
cli_real_env = cli_env
cli_real_env.set('ACCELCAL_REAL_DATA', real_data_dir)
test('cli-real-data', python3,
    args: cli_pytest_args + ['-s', files('test_real_data_cli.py')],
    env: cli_real_env, depends: calib_wizard, suite: 'real-data', timeout: 300)

test('cli-check-offline', python3,
    args: cli_pytest_args + [files('test_check_offline.py')],
    env: cli_env, depends: calib_wizard, suite: 'unit', timeout: 120)

test('cli-completion-man', python3,
    args: cli_pytest_args + [files('test_completion.py')],
    env: cli_env, depends: calib_wizard, suite: 'unit', timeout: 60)

# With the daemon: only once accelcald links (it needs the libiio source).
cli_env.set('ACCELCALD', accelcald.full_path())
test('cli-daemon', emulated_mpu6050,
    args: ['--'] + cli_pytest + [files('test_cli_daemon.py')],
    env: cli_env, depends: [calib_wizard, accelcald], priority: 40, suite: 'integration',
    timeout: 600)
test('cli-check-live', emulated_mpu6050,
    args: ['--'] + cli_pytest + [files('test_check_live.py')],
    env: cli_env, depends: [calib_wizard, accelcald], suite: 'integration',
    timeout: 600)
test('cli-interactive', emulated_mpu6050,
    args: ['--'] + cli_pytest + [files('test_cli_interactive.py')],
    env: cli_env, depends: [calib_wizard, accelcald], priority: 30, suite: 'integration',
    timeout: 600)
test('cli-history', emulated_mpu6050,
    args: ['--'] + cli_pytest + [files('test_cli_history.py')],
    env: cli_env, depends: [calib_wizard, accelcald], suite: 'integration',
    timeout: 600)
# A warm-up recorded, stopped, resumed, fitted and stored (issue 16): the
# emulator's zero-g drift set, its sensitivity drift off (thermal compensation
# models the offset only).
test('cli-thermal', emulated_mpu6050,
    args: ['--temp-drift', '0.5,0.5,0.9', '--sensitivity-drift', '0', '--'] + cli_pytest +
        ['-s', files('test_cli_thermal.py')],
    env: cli_env, depends: [calib_wizard, accelcald], suite: 'integration',
    timeout: 300)
