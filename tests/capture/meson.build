# Capture formats, recordings, still detection, screening, pose design and
# the calibration pipeline.  Recordings made by other people (outside this
# tree: -Dreal-data-dir, default ../shared/data/real) are their own suite,
# 'real-data': a source package has no such folder, so its build runs only
# the self-contained 'unit' suite, and CI runs 'real-data' by name.
real_data_dir = get_option('real-data-dir')
if real_data_dir == ''
    real_data_dir = meson.project_source_root() / '..' / 'shared' / 'data' / 'real'
endif

# One program for the folder's unit tests: GoogleTest, Eigen and the capture
# code are compiled once per eight files (a unity build) instead of once per
# file.
test('capture-unit',
    executable('capture-unit-tests',
        'capture_calibrate_test.cpp',
        'capture_format_test.cpp',
        'capture_pose_design_test.cpp',
        'capture_screening_test.cpp',
        'capture_still_detector_test.cpp',
        'capture_temperature_trend_test.cpp',
        dependencies: [capture_dep, test_support_dep, gtest_dep]),
    suite: 'unit', protocol: 'gtest', timeout: 120)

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
