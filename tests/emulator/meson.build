# The emulated MPU6050 checked with libiio's own tools (iio_info, iio_attr,
# iio_readdev) inside its private mount namespace.  Root is needed; the
# wrapper exits 77 only where a mount namespace cannot be made.
emulated_mpu6050 = find_program('emulated-mpu6050')
emuctl = find_program('emuctl')
emulator_env = environment(pytest_env)
emu_pytest = [python3.full_path()] + pytest_args

test('emulator-libiio', emulated_mpu6050,
    args: ['--'] + emu_pytest + [files('test_emulator.py')],
    env: emulator_env, suite: 'integration', timeout: 120)
test('emulator-no-buffer', emulated_mpu6050,
    args: ['--no-buffer', '--'] + emu_pytest + [files('test_no_buffer.py')],
    env: emulator_env, suite: 'integration', timeout: 60)
test('emulator-gyro', emulated_mpu6050,
    args: ['--'] + emu_pytest + [files('test_gyro.py')],
    env: emulator_env, suite: 'integration', timeout: 120)
test('emulator-no-gyro', emulated_mpu6050,
    args: ['--no-gyro', '--'] + emu_pytest + [files('test_no_gyro.py')],
    env: emulator_env, suite: 'integration', timeout: 60)
