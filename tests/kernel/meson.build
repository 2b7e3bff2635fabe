# The real, unmodified inv_mpu6050 driver on Debian's stock kernel under QEMU,
# with the project's emulated MPU6050 i2c chip module (docs/kernel-rig.md).
# Suite 'kernel'.  Each test boots the guest once; boot and Python start-up take
# 7-25 s of it under TCG, depending on the host load (docs/kernel-rig.md).
kernel_rig = get_option('kernel-rig')
if kernel_rig.disabled()
    subdir_done()
endif

run_rig = find_program('run-rig.sh')
kernel_version = run_command('kernel-version.sh', check: false)
rig_depends = []
rig_vars = {
    'ACCELCAL_SOURCE_DIR': meson.project_source_root(),
    'ACCELCAL_BUILD_DIR': meson.project_build_root(),
}

if kernel_version.returncode() == 0
    chip_module = custom_target('mpu6050_chip.ko',
        input: files('mpu6050_chip/mpu6050_chip.c', 'mpu6050_chip/Kbuild'),
        output: 'mpu6050_chip.ko',
        command: [files('build-module.sh'), kernel_version.stdout().strip(),
                  meson.current_source_dir() / 'mpu6050_chip', '@OUTPUT@'],
        build_by_default: true)
    rig_depends += chip_module
    rig_vars += {'ACCELCAL_CHIP_MODULE': chip_module.full_path()}
elif kernel_rig.enabled()
    error('kernel-rig: ' + kernel_version.stderr().strip())
else
    # The test still runs, and says why it skips.
    message('kernel rig: ' + kernel_version.stderr().strip())
endif

rig_work = meson.current_build_dir() / 'rig'
# The guest's PATH is /bin:/sbin: Debian's python3, not a developer's pyenv
# shim (whose bash start-up alone takes seconds under emulation).
guest_tests = ['python3', meson.current_source_dir() / 'guest' / 'rig_test.py']

test('kernel-driver', run_rig,
    args: ['--work', rig_work, '--name', 'driver', '--timeout', '220', '--',
           guest_tests + ['test_driver']],
    env: rig_vars,
    depends: rig_depends,
    suite: 'kernel',
    timeout: 240)

# The gyroscope through the driver (issue 24): anglvel channels, scales,
# buffered records against the chip's true rate, gain, bias, noise and drift.
test('kernel-gyro', run_rig,
    args: ['--work', rig_work, '--name', 'gyro', '--timeout', '220', '--',
           guest_tests + ['test_gyro']],
    env: rig_vars,
    depends: rig_depends,
    suite: 'kernel',
    timeout: 240)

# Figures for docs/benchmarks.md: `meson test -C build --benchmark kernel-rig`.
benchmark('kernel-rig', run_rig,
    args: ['--work', rig_work, '--name', 'bench', '--timeout', '220', '--',
           'python3', meson.current_source_dir() / 'guest' / 'bench_rig.py'],
    env: rig_vars,
    depends: rig_depends,
    timeout: 240)

# The host-built daemon and CLI on the real driver.
daemon_vars = rig_vars + {
    'ACCELCAL_ACCELCALD': accelcald.full_path(),
    'ACCELCAL_CALIB_WIZARD': calib_wizard.full_path(),
}
test('kernel-daemon', run_rig,
    args: ['--work', rig_work, '--name', 'daemon', '--timeout', '280', '--',
           guest_tests + ['test_daemon']],
    env: daemon_vars,
    depends: rig_depends + [accelcald, calib_wizard],
    suite: 'kernel',
    timeout: 300)

# The package's udev rule run by systemd-udevd on the driver's real "add"
# uevent: the device and the attributes accelcald writes go to group
# accelcald, nothing to the readers' group accelcal (issue 15).
test('kernel-udev', run_rig,
    args: ['--work', rig_work, '--name', 'udev', '--timeout', '220', '--',
           guest_tests + ['test_udev']],
    env: daemon_vars,
    depends: rig_depends + [accelcald],
    suite: 'kernel',
    timeout: 240)

# The wake-up path through the real driver (issue 17): accelcald at 1 kHz,
# one 2 ms client and one default client, figures as measured under TCG
# (docs/benchmarks.md, "latency"):
# `meson test -C build --benchmark kernel-latency --verbose`.
benchmark('kernel-latency', run_rig,
    args: ['--work', rig_work, '--name', 'latency', '--timeout', '220', '--',
           'python3', meson.current_source_dir() / 'guest' / 'bench_latency_rig.py', '20'],
    env: daemon_vars + {'ACCELCAL_STREAM_BENCH': stream_bench.full_path()},
    depends: rig_depends + [accelcald, stream_bench],
    suite: 'kernel',
    timeout: 240)
