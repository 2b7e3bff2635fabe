# The calibration wizard state machine, driven by scripted samples from the
# simulated MPU6050.
wizard_test = executable('wizard-test', 'wizard_test.cpp',
    dependencies: [wizard_dep, test_support_dep, gtest_dep])
test('wizard', wizard_test, suite: 'unit')

# The no-stall property: seeded random sequences of moves, taps, holds and
# wrong poses, each ending in a rest that must be captured in time.
wizard_no_stall_test = executable('wizard-no-stall-test', 'wizard_no_stall_test.cpp',
    dependencies: [wizard_dep, test_support_dep, gtest_dep, fmt_dep])
test('wizard-no-stall', wizard_no_stall_test, suite: 'unit', timeout: 120)

# The gyro's moves between the poses (issue 24, item 4): what the wizard
# keeps of each for the gyro's scale fit, and when it drops one.
test('wizard-gyro-moves',
    executable('wizard-gyro-moves-test', 'gyro_moves_test.cpp',
        dependencies: [wizard_dep, test_support_dep, gtest_dep]),
    suite: 'unit')
