# Test suites: 'unit' (pure code, well under a second each), 'integration'
# (real libiio on the emulated MPU6050, a private dbus-daemon, real socket
# clients), 'kernel' (the real inv_mpu6050 driver under QEMU), 'packaging'.
# Benchmarks are meson benchmark() targets: `meson test --benchmark`.
gtest_dep = dependency('gtest', main: true)
gmock_dep = dependency('gmock')
benchmark_dep = dependency('benchmark', required: false)
pytest = [python3, '-m', 'pytest', '-q', '-p', 'no:cacheprovider']

subdir('support')
foreach area : ['fit', 'capture', 'wizard', 'session', 'store', 'sensor', 'drift', 'emulator', 'stream', 'client', 'service', 'bus', 'cli', 'packaging', 'kernel', 'fuzz', 'reliability']
    subdir(area)
endforeach
