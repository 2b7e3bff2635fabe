# Capture formats, recordings, still detection, screening, pose design and
# the calibration pipeline; real recorded data from ../shared/data/real.
real_data_dir = meson.project_source_root() / '..' / 'shared' / 'data' / 'real'

capture_test_args = ['-DACCELCAL_REAL_DATA="' + real_data_dir + '"']

real_data_test = executable('capture-real-data-test', 'real_data_test.cpp',
    cpp_args: capture_test_args,
    dependencies: [capture_dep, gtest_dep])
test('capture-real-data', real_data_test, suite: 'unit', timeout: 120)
