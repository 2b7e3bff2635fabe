# The drift watch (daemon/drift), pure: the simulated MPU6050 calibrated by
# the product's pipeline, then used for simulated hours; the gyro's bias from
# the same rests.
drift_estimator_test = executable('drift-estimator-test', 'drift_estimator_test.cpp',
    'gyro_bias_estimator_test.cpp',
    dependencies: [drift_dep, capture_dep, test_support_dep, gtest_dep])
test('drift-estimator', drift_estimator_test, suite: 'unit', timeout: 120)

if benchmark_dep.found()
    drift_benchmark = executable('drift-benchmark', 'drift_benchmark.cpp',
        dependencies: [drift_dep, test_support_dep, benchmark_dep])
    benchmark('drift-watch', drift_benchmark, timeout: 120)
endif
