# calib-wizard: unit tests of its parsing and rendering, the offline fit on
# simulated captures, and the whole program against accelcald on the emulated
# MPU6050 over a private bus (the interactive run in a real terminal, tmux).
cli_unit_tests = executable('cli-unit-tests',
    'calibration_export_test.cpp',
    'error_chart_test.cpp',
    'gravity_choice_test.cpp',
    'options_test.cpp',
    'pose_drawing_test.cpp',
    'report_test.cpp',
    'run_screen_test.cpp',
    'status_test.cpp',
    'summary_test.cpp',
    dependencies: [cli_commands_dep, gtest_dep])
test('cli-unit', cli_unit_tests, suite: 'unit')
cli_thermal_unit_tests = executable('cli-thermal-unit-tests', 'thermal_test.cpp',
    dependencies: [cli_commands_dep, gtest_dep])
test('cli-thermal-unit', cli_thermal_unit_tests, suite: 'unit')

cli_env = environment(pytest_env + {'CALIB_WIZARD': calib_wizard.full_path()})
if meson.is_cross_build()
    # python3 is native, so meson does not set MESON_EXE_WRAPPER for these.
    cli_env.set('MESON_EXE_WRAPPER', meson.get_external_property('exe_wrapper_command', ''))
endif
cli_pytest = [python3.full_path()] + pytest_args
# Public recordings (../shared/data/real): their own suite, like capture-real-data.
cli_real_env = cli_env
cli_real_env.set('ACCELCAL_REAL_DATA', real_data_dir)
# Without the daemon. Each: [name, script, suite, timeout, pytest's options].
foreach t : [
    ['cli-fit-offline', 'test_fit_offline.py', 'unit', 120, []],
    ['cli-real-data', 'test_real_data_cli.py', 'real-data', 300, ['-s']],
    ['cli-check-offline', 'test_check_offline.py', 'unit', 120, []],
    ['cli-thermal-offline', 'test_thermal_offline.py', 'unit', 120, []],
    ['cli-completion-man', 'test_completion.py', 'unit', 60, []],
    ['cli-error-chart', 'test_error_chart.py', 'unit', 60, []],
    # The folders of tools/calib_wizard/ as layers: no include points upward.
    ['cli-layering', 'test_layering.py', 'unit', 30, []],
]
    test(t[0], python3,
        args: pytest_args + t[4] + [files(t[1])],
        env: t[2] == 'real-data' ? cli_real_env : cli_env, depends: calib_wizard,
        suite: t[2], timeout: t[3])
endforeach

# With the daemon: only once accelcald links (it needs the libiio source).
cli_env.set('ACCELCALD', accelcald.full_path())
cli_env.prepend('PYTHONPATH', pytest_shard_dir)
# Each: [name, script, timeout, priority (0 is meson's default), the emulator's
# options, pytest's options, shards (tests/meson.build)].
foreach t : [
    # Not sharded: its tests build on each other (one calibrates, the next
    # fits what it exported).
    ['cli-daemon', 'test_cli_daemon.py', 600, 40, [], [], 1],
    ['cli-check-live', 'test_check_live.py', 600, 0, [], [], 1],
    ['cli-interactive', 'test_cli_interactive.py', 600, 30, [], [], 2],
    ['cli-history', 'test_cli_history.py', 600, 0, [], [], 1],
    # calib-wizard report rendered by headless Chromium (issue 27).
    ['cli-report-browser', 'test_report_browser.py', 600, 0, [], [], 1],
    # A warm-up recorded, stopped, resumed, fitted and stored (issue 16): the
    # emulator's zero-g drift set, its sensitivity drift off (thermal
    # compensation models the offset only), and the gyro's bias moving with
    # temperature (issue 24: b(T) fitted from the same recording).
    ['cli-thermal', 'test_cli_thermal.py', 300, 0,
        ['--temp-drift', '0.5,0.5,0.9', '--sensitivity-drift', '0',
         '--gyro-temp-coef', '0.05,-0.04,0.08'], ['-s'], 1],
]
    foreach shard : pytest_shards[t[6].to_string()]
        test(t[0] + shard[0], emulated_mpu6050,
            args: t[4] + ['--'] + cli_pytest + t[5] + shard[1] + [files(t[1])],
            env: cli_env, depends: [calib_wizard, accelcald], priority: t[3],
            suite: 'integration', timeout: t[2])
    endforeach
endforeach
