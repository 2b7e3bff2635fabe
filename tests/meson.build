# Test suites: 'unit' (pure code, well under a second each), 'integration'
# (real libiio on the emulated MPU6050, a private dbus-daemon, real socket
# clients), 'kernel' (the real inv_mpu6050 driver under QEMU), 'packaging'.
# Benchmarks are meson benchmark() targets: `meson test --benchmark`.
gtest_dep = dependency('gtest', main: true)
gmock_dep = dependency('gmock')
benchmark_dep = dependency('benchmark', required: false)
# pytest as the Python tests run it: test() takes no program objects in
# args, so the interpreter is spelled as a path; no cache and no bytecode
# beside the sources.
pytest_args = ['-m', 'pytest', '-q', '-p', 'no:cacheprovider']
pytest_env = {'PYTHONDONTWRITEBYTECODE': '1'}
# A long integration module runs as several meson tests, each a share of its
# tests (`-p pytest_shard --shard K/N`, tests/support/pytest_shard.py), so
# that one module does not set the length of its suite.  The tests of such a
# module need tests/support on PYTHONPATH.
pytest_shard_dir = meson.current_source_dir() / 'support'
# The shards of a module split in N: [suffix of the test's name, pytest's
# options] each; one shard, the module whole, for N = 1.
pytest_shards = {}
foreach n : [1, 2, 3]
    shards = []
    foreach k : range(1, n + 1)
        shards += [n == 1 ? ['', []] : ['-@0@of@1@'.format(k, n),
            ['-p', 'pytest_shard', '--shard', '@0@/@1@'.format(k, n)]]]
    endforeach
    pytest_shards += {n.to_string(): shards}
endforeach
# Debian's interpreter, for the tests that need python3-dbus and python3-gi
# (installed for it), whatever other python3 comes first on PATH.
system_pytest = [find_program('/usr/bin/python3', 'python3').full_path()] + pytest_args

subdir('support')
foreach area : ['fit', 'capture', 'wizard', 'session', 'store', 'sensor', 'drift', 'emulator', 'stream', 'client', 'service', 'bus', 'cli', 'metrics', 'packaging', 'kernel', 'fuzz', 'reliability']
    subdir(area)
endforeach
# The booted system (docs/system-rig.md): after kernel, whose module it
# boots with, and after packaging, whose .debs it installs.
subdir('system')
