# Unit tests of daemon/fit and of the shared test support (tests/support).
# One program for the folder: GoogleTest, Eigen and the fit are compiled once
# per eight files (a unity build) instead of once per file.
test('fit-unit',
    executable('fit-unit-tests',
        'accuracy_test.cpp',
        'allan_test.cpp',
        'design_test.cpp',
        'fit_test.cpp',
        'gravity_test.cpp',
        'gyro_test.cpp',
        'model_test.cpp',
        'plausibility_test.cpp',
        'simulated_mpu6050_test.cpp',
        'six_position_test.cpp',
        'thermal_test.cpp',
        dependencies: [fit_dep, test_support_dep, gtest_dep]),
    suite: 'unit', protocol: 'gtest', timeout: 120)

# Benchmarks need Google Benchmark; without it nothing is built.
if benchmark_dep.found()
    fit_benchmark = executable('fit_benchmark', 'fit_benchmark.cpp',
        dependencies: [fit_dep, test_support_dep, benchmark_dep])
    benchmark('fit', fit_benchmark, args: ['--benchmark_min_time=0.2'])
endif
