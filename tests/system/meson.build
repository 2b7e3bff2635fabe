# The packaged service on a booted system (docs/system-rig.md): systemd as
# PID 1 in a QEMU guest on Debian's stock kernel, udev, D-Bus, polkit, the
# real inv_mpu6050 driver on the kernel rig's emulated chip, and the .debs
# that the packaging suite built in this run installed with apt.
# Suite 'system'.  It needs the kernel rig's module (tests/kernel).
run_system = find_program('run-system.sh')
system_work = meson.current_build_dir() / 'rig'
# Where tests/packaging/conftest.py leaves the .debs it built: packaging-deb
# runs before this test, in the same `meson test` (is_parallel false, and
# defined earlier) or in an earlier one (CI's lane: scripts/quickstart.sh).
deb_dir = meson.project_build_root() / 'debs'

system_vars = {
    'ACCELCAL_SOURCE_DIR': meson.project_source_root(),
    'ACCELCAL_DEB_DIR': deb_dir,
    'PYTHONPATH': meson.current_source_dir() / 'guest',
}
if kernel_rig.disabled()
    subdir_done()
endif
if kernel_version.returncode() == 0
    system_vars += {'ACCELCAL_CHIP_MODULE': chip_module.full_path()}
endif

test('system', files('system-tests.sh'),
    args: [run_system.full_path(), system_work],
    env: system_vars,
    depends: rig_depends,
    suite: 'system',
    # A hang detector, not a speed limit: the two boots' own timeouts
    # (system-tests.sh, 1800 + 900 s) and the KVM probe, with room to spare.
    timeout: 3000)
