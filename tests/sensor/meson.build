# Unit tests of the pure sensor code, and integration tests of the libiio
# source against the emulated MPU6050 (real libiio 0.24, run inside
# tests/emulator/emulated-mpu6050; root needed, as on CI).

# One program for the folder's unit tests: GoogleTest and the sensor code are
# compiled once per eight files (a unity build) instead of once per file.
test('sensor-unit',
    executable('sensor-unit-tests',
        'correction_test.cpp',
        'iio_text_test.cpp',
        'inv_mpu6050_family_test.cpp',
        'scan_element_test.cpp',
        'timestamp_tracker_test.cpp',
        dependencies: [sensor_dep, reading_dep, gtest_dep]),
    suite: 'unit', protocol: 'gtest')

iio_source_test = executable('iio_source_test', 'iio_source_test.cpp', 'emu_control.cpp',
    dependencies: [sensor_dep, gtest_dep, json_dep, eigen_dep, fmt_dep])
emulator_prog = find_program('../emulator/emulated-mpu6050')

# Each group needs its own emulated device.
foreach group : [
        ['buffered', [], 'EmulatedDevice.Buffered*:EmulatedDevice.Malformed*:EmulatedDevice.DeviceSelection'],
        ['polled', ['--no-buffer'], 'EmulatedDevice.Polled*'],
        ['family', ['--name', 'icm20608'], 'EmulatedDevice.Family*'],
    ]
    test('sensor-iio-' + group[0], emulator_prog,
        args: group[1] + ['--', iio_source_test, '--gtest_filter=' + group[2]],
        suite: 'integration', timeout: 180, is_parallel: group[0] != 'buffered')
endforeach
# The gyroscope (issue 24), one emulated device per group.
iio_gyro_test = executable('iio_gyro_test', 'iio_gyro_test.cpp', 'emu_control.cpp',
    dependencies: [sensor_dep, gtest_dep, json_dep, eigen_dep, fmt_dep])
foreach group : [
        ['buffered', [], 'GyroDevice.Buffered*:GyroDevice.Config*:GyroDevice.Malformed*'],
        ['polled', ['--no-buffer'], 'GyroDevice.Polled*'],
        ['absent', ['--no-gyro'], 'GyroDevice.Absent*'],
    ]
    test('sensor-gyro-' + group[0], emulator_prog,
        args: group[1] + ['--', iio_gyro_test, '--gtest_filter=' + group[2]],
        suite: 'integration', timeout: 120)
endforeach
# ip: — iiod serves the emulated device in a private network namespace.
test('sensor-iio-network', emulator_prog,
    args: ['--', find_program('unshare').full_path(), '-n', files('with-iiod.sh'), iio_source_test,
        '--gtest_filter=EmulatedDevice.Network*'],
    suite: 'integration', timeout: 120)

# CPU per sample from the buffer to a corrected sample, at 1 kHz
# (docs/benchmarks.md, "## sensor").
if benchmark_dep.found()
    iio_source_benchmark = executable('iio_source_benchmark', 'iio_source_benchmark.cpp',
        dependencies: [sensor_dep, reading_dep, benchmark_dep])
    benchmark('sensor-iio-1khz', emulator_prog,
        args: ['--rate', '1000', '--', iio_source_benchmark], timeout: 120)
endif
