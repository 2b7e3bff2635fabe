# The calibration session (daemon/session), pure: no bus, no loop.  The
# store is a committer the test completes; samples come from the simulated
# MPU6050.
session_test = executable('session-test', 'session_test.cpp',
    dependencies: [session_dep, test_support_dep, gtest_dep])
test('session', session_test, suite: 'unit')
# The gyro's bias from the still poses (issue 24).
test('session-gyro-bias',
    executable('session-gyro-bias-test', 'gyro_bias_test.cpp',
        dependencies: [session_dep, gtest_dep]),
    suite: 'unit')
# ... and its scale and misalignment from the moves between them (issue 24,
# item 4).
test('session-gyro-scale',
    executable('session-gyro-scale-test', 'gyro_scale_test.cpp',
        dependencies: [session_dep, test_support_dep, gtest_dep]),
    suite: 'unit')
