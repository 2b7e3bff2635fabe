# Unit tests of daemon/fit and of the shared test support (tests/support).
fit_tests = [
    'accuracy',
    'allan',
    'design',
    'fit',
    'gravity',
    'gyro',
    'model',
    'plausibility',
    'simulated_mpu6050',
    'six_position',
    'thermal',
]

foreach name : fit_tests
    exe = executable('fit_' + name + '_test', name + '_test.cpp',
        dependencies: [fit_dep, test_support_dep, gtest_dep])
    test('fit_' + name, exe, suite: 'unit', protocol: 'gtest')
endforeach

# Benchmarks need Google Benchmark; without it nothing is built.
if benchmark_dep.found()
    fit_benchmark = executable('fit_benchmark', 'fit_benchmark.cpp',
        dependencies: [fit_dep, test_support_dep, benchmark_dep])
    benchmark('fit', fit_benchmark, args: ['--benchmark_min_time=0.2'])
endif
