# The calibration wizard state machine, driven by scripted samples from the
# simulated MPU6050.
wizard_test = executable('wizard-test', 'wizard_test.cpp',
    dependencies: [wizard_dep, test_support_dep, gtest_dep])
test('wizard', wizard_test, suite: 'unit')
