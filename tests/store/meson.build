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
