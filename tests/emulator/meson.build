# The emulated MPU6050 checked with libiio's own tools (iio_info, iio_attr,
# iio_readdev) inside its private mount namespace.  Root is needed; the
# wrapper exits 77 only where a mount namespace cannot be made.
emulated_mpu6050 = find_program('emulated-mpu6050')
emuctl = find_program('emuctl')
emulator_env = environment(pytest_env)
emu_pytest = [python3.full_path()] + pytest_args

# Each: [name, the emulator's options, the module, timeout].
foreach t : [
    ['emulator-libiio', [], 'test_emulator.py', 120],
    ['emulator-no-buffer', ['--no-buffer'], 'test_no_buffer.py', 60],
    ['emulator-gyro', [], 'test_gyro.py', 120],
    ['emulator-no-gyro', ['--no-gyro'], 'test_no_gyro.py', 60],
]
    test(t[0], emulated_mpu6050,
        args: t[1] + ['--'] + emu_pytest + [files(t[2])],
        env: emulator_env, suite: 'integration', timeout: t[3])
endforeach
