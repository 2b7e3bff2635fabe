# Calibration store and daemon configuration (daemon/store/).
store_test_env = ['LC_ALL=C.UTF-8']

test('store-calibration',
    executable('calibration_store_test', 'calibration_store_test.cpp',
        dependencies: [store_dep, gtest_dep]),
    suite: 'unit', env: store_test_env)

test('store-daemon-config',
    executable('daemon_config_test', 'daemon_config_test.cpp',
        dependencies: [store_dep, gtest_dep],
        cpp_args: ['-DACCELCAL_SOURCE_ROOT="@0@"'.format(meson.project_source_root())]),
    suite: 'unit', env: store_test_env)

# Save on a read-only and on a full store directory: real tmpfs mounts in a
# private mount namespace (a user namespace too when not root).
gtest_nomain_dep = dependency('gtest', main: false)
test('store-faults',
    executable('store_faults_test', 'store_faults_test.cpp', 'mount_namespace.cpp',
        dependencies: [store_dep, gtest_nomain_dep]),
    suite: 'unit', env: store_test_env)

test('store-crash-consistency',
    executable('crash_consistency_test', 'crash_consistency_test.cpp',
        dependencies: [store_dep, gtest_dep]),
    suite: 'unit', env: store_test_env, timeout: 120)

test('store-hardware-offsets',
    executable('hardware_offsets_test', 'hardware_offsets_test.cpp',
        dependencies: [store_dep, gtest_dep]),
    suite: 'unit', env: store_test_env)

test('store-history',
    executable('calibration_history_test', 'calibration_history_test.cpp',
        dependencies: [store_dep, gtest_dep]),
    suite: 'unit', env: store_test_env)
