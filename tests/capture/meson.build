# Capture formats, recordings, still detection, screening, pose design and
# the calibration pipeline.  Recordings made by other people (outside this
# tree: -Dreal-data-dir, default ../shared/data/real) are their own suite,
# 'real-data': a source package has no such folder, so its build runs only
# the self-contained 'unit' suite, and CI runs 'real-data' by name.
real_data_dir = get_option('real-data-dir')
if real_data_dir == ''
    real_data_dir = meson.project_source_root() / '..' / 'shared' / 'data' / 'real'
endif

foreach name : ['capture_format', 'capture_still_detector', 'capture_pose_design',
        'capture_screening', 'capture_calibrate', 'capture_temperature_trend']
    exe = executable(name.replace('_', '-') + '-test', name + '_test.cpp',
        dependencies: [capture_dep, test_support_dep, gtest_dep])
    test(name.replace('_', '-'), exe, suite: 'unit')
endforeach

real_data_test = executable('capture-real-data-test', 'capture_real_data_test.cpp',
    cpp_args: ['-DACCELCAL_REAL_DATA="' + real_data_dir + '"'],
    dependencies: [capture_dep, drift_dep, gtest_dep])
test('capture-real-data', real_data_test, suite: 'real-data', timeout: 120)

if benchmark_dep.found()
    capture_benchmark = executable('capture-benchmark', 'capture_benchmark.cpp',
        cpp_args: ['-DACCELCAL_REAL_DATA="' + real_data_dir + '"'],
        dependencies: [capture_dep, test_support_dep, benchmark_dep])
    benchmark('capture-calibrate', capture_benchmark, timeout: 300)
endif

# The gyroscope's calibration on the recordings with gyro columns.
test('capture-gyro-real-data',
    executable('capture-gyro-real-data-test', 'gyro_real_data_test.cpp',
        cpp_args: ['-DACCELCAL_REAL_DATA="' + real_data_dir + '"'],
        dependencies: [capture_dep, gtest_dep]),
    suite: 'real-data', timeout: 120)
