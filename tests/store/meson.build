# Calibration store and daemon configuration (daemon/store/).
store_test_env = ['LC_ALL=C.UTF-8']

# store-faults saves on a read-only and on a full store directory: real tmpfs
# mounts in a private mount namespace (a user namespace too when not root), so
# it has its own main.
gtest_nomain_dep = dependency('gtest', main: false)
# Each: [test name, executable (its source is the name + .cpp), timeout (30 is
# meson's default)].
foreach t : [
    ['store-calibration', 'calibration_store_test', 30],
    ['store-daemon-config', 'daemon_config_test', 30],
    ['store-faults', 'store_faults_test', 30],
    ['store-crash-consistency', 'crash_consistency_test', 120],
    ['store-hardware-offsets', 'hardware_offsets_test', 30],
    ['store-gyro', 'gyro_calibration_test', 30],
    ['store-history', 'calibration_history_test', 30],
    ['store-file-read', 'file_read_test', 30], # base/file_read.h
]
    faults = t[0] == 'store-faults'
    test(t[0],
        executable(t[1], t[1] + '.cpp', faults ? ['mount_namespace.cpp'] : [],
            dependencies: [store_dep, faults ? gtest_nomain_dep : gtest_dep],
            cpp_args: t[0] != 'store-daemon-config' ? [] :
                ['-DACCELCAL_SOURCE_ROOT="@0@"'.format(meson.project_source_root())]),
        suite: 'unit', env: store_test_env, timeout: t[2])
endforeach
