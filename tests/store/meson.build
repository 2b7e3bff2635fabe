# Calibration store and daemon configuration (daemon/store/).
store_test_env = ['LC_ALL=C.UTF-8']

# One program for the folder's unit tests: GoogleTest, Eigen and the store
# are compiled once per eight files (a unity build) instead of once per file.
# store-faults saves on a read-only and on a full store directory: real tmpfs
# mounts in a private mount namespace (a user namespace too when not root), so
# it is a program of its own, with its own main.
gtest_nomain_dep = dependency('gtest', main: false)
test('store-unit',
    executable('store-unit-tests',
        'calibration_store_test.cpp',
        'calibration_history_test.cpp',
        'crash_consistency_test.cpp',
        'daemon_config_test.cpp',
        'file_read_test.cpp', # base/file_read.h
        'gyro_calibration_test.cpp',
        'gyro_thermal_store_test.cpp',
        'hardware_offsets_test.cpp',
        dependencies: [store_dep, gtest_dep],
        cpp_args: ['-DACCELCAL_SOURCE_ROOT="@0@"'.format(meson.project_source_root())]),
    suite: 'unit', env: store_test_env, protocol: 'gtest', timeout: 180)
test('store-faults',
    executable('store_faults_test', 'store_faults_test.cpp', 'mount_namespace.cpp',
        dependencies: [store_dep, gtest_nomain_dep]),
    suite: 'unit', env: store_test_env)
