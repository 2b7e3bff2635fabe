# libaccelcal and the Python module accelcal: the C library against the
# stream server in process ('unit'), both against accelcald on the emulated
# MPU6050 and through a TCP socket-proxyd ('integration').
client_test = executable('client-test', 'client_test.cpp',
    link_with: stream_test_util,
    include_directories: include_directories('../stream'),
    dependencies: [stream_dep, libaccelcal_dep, gtest_dep])
test('client-library', client_test, suite: 'unit', timeout: 120)

# The examples of docs/examples, built here against the library in the tree
# (the packaging suite builds one against the installed package).
client_examples = []
foreach example : ['accel_client', 'accel_poll', 'imu_client']
    client_examples += executable(example.replace('_', '-') + '-example',
        meson.project_source_root() / 'docs/examples' / example + '.c',
        dependencies: libaccelcal_dep,
        override_options: ['c_std=c11'])
endforeach
client_probe = executable('client-probe', 'client_probe.c',
    dependencies: libaccelcal_dep,
    override_options: ['c_std=c11'])

client_env = pytest_env + {
    'PYTHONPATH': python_module_dir,
    'STREAM_HARNESS': stream_harness.full_path(),
    'ACCEL_CLIENT_C': client_examples[0].full_path(),
    'ACCEL_POLL_C': client_examples[1].full_path(),
    'IMU_CLIENT_C': client_examples[2].full_path(),
    'CLIENT_PROBE': client_probe.full_path(),
    'ACCELCAL_SOURCE_ROOT': meson.project_source_root(),
}
test('client-examples', python3,
    args: pytest_args + [files('test_client_examples.py')],
    suite: 'integration', timeout: 300,
    workdir: meson.current_source_dir(),
    depends: [stream_harness, client_examples],
    env: client_env)

# The Python module's wire format against include/accelcal/wire.h.
test('client-wire-header', python3,
    args: pytest_args + [files('test_wire_header.py')],
    suite: 'unit', timeout: 60,
    workdir: meson.current_source_dir(),
    env: client_env)

# Peers that are not accelcald (silent, another protocol, readings without
# HELLO): the examples and the module refuse them in one line.
test('client-not-accelcald', python3,
    args: pytest_args + [files('test_not_accelcald.py')],
    suite: 'integration', timeout: 300,
    workdir: meson.current_source_dir(),
    depends: client_examples,
    env: client_env)

# Against accelcald on the emulated MPU6050, restarts and TCP included.
test('client-daemon', emulated_mpu6050,
    args: ['--rate', '200', '--'] + system_pytest + [files('test_client_daemon.py')],
    env: client_env + {'ACCELCALD': accelcald.full_path()},
    workdir: meson.current_source_dir(),
    depends: [accelcald, client_probe], suite: 'integration', timeout: 300)

# The build tree's accelcal-uninstalled.pc: a client compiled through it
# with the build machine's cc and run, so not in the unit suite that the
# cross builds run under qemu-user.
test('client-uninstalled-pc', python3,
    args: pytest_args + [files('test_uninstalled_pc.py')],
    suite: 'integration', timeout: 120,
    workdir: meson.current_source_dir(),
    depends: [libaccelcal],
    env: pytest_env + {'ACCELCAL_BUILD_ROOT': meson.project_build_root()})
