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
