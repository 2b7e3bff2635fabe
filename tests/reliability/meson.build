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

rel_env = environment(pytest_env + {
    'ACCELCALD': accelcald.full_path(),
    'ACCELCAL_STORE_CHECK': store_check.full_path(),
    'ACCELCAL_EMULATOR_DIR': meson.project_source_root() / 'tests' / 'emulator',
    'ACCELCAL_BUS_TESTS_DIR': meson.project_source_root() / 'tests' / 'bus',
    'ACCELCAL_DBUS_POLICY': meson.project_source_root() / 'conf' / 'io.accelcal.Calibrator1.conf',
})
rel_env.prepend('PYTHONPATH', pytest_shard_dir)
# Each: [name, script, timeout, priority (0 is meson's default), whether it
# judges the store with store-check, shards (tests/meson.build)].
foreach t : [
    # The CI run: a few dozen kills (RELIABILITY_CRASH_ITERATIONS overrides;
    # scripts/crash-save-run.sh does the recorded >= 1000).
    ['reliability-crash-save', 'test_crash_save.py', 300, 0, true, 1],
    # Not sharded: its 100 unplug/plug cycles are one test of five minutes,
    # and it starts first (priority) so that the rest of the suite runs beside it.
    ['reliability-faults', 'test_faults.py', 600, 50, true, 1],
    # Issue 15: a FIFO, link, directory or huge file in place of the store or
    # config; the split of the sensor's rights between accelcald and the
    # readers' group accelcal.
    ['reliability-files', 'test_files.py', 300, 0, false, 1],
    ['reliability-privileges', 'test_privileges.py', 300, 0, true, 1],
    ['reliability-security', 'test_security.py', 300, 0, false, 1],
]
    foreach shard : pytest_shards[t[5].to_string()]
        test(t[0] + shard[0], emulated_mpu6050,
            args: ['--'] + system_pytest + shard[1] + [files(t[1])],
            env: rel_env, depends: t[4] ? [accelcald, store_check] : [accelcald],
            priority: t[3], suite: 'integration', timeout: t[2])
    endforeach
endforeach
