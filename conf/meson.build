# System integration: systemd units, udev rule, D-Bus policy and activation
# file, polkit action, sysusers/tmpfiles, the default accelcald.conf and the
# introspection reference.  Locations come from systemd.pc/udev.pc where
# they exist (Debian 12: /lib/systemd/system, /lib/udev), else from the prefix.
fs = import('fs')
prefix = get_option('prefix')
datadir = prefix / get_option('datadir')
sysconfdir = prefix / get_option('sysconfdir')

systemd_pc = dependency('systemd', required: false)
udev_pc = dependency('udev', required: false)

systemdsystemunitdir = get_option('systemdsystemunitdir')
if systemdsystemunitdir == ''
    systemdsystemunitdir = systemd_pc.found() \
        ? systemd_pc.get_variable(pkgconfig: 'systemdsystemunitdir') \
        : prefix / 'lib' / 'systemd' / 'system'
endif
sysusersdir = systemd_pc.found() \
    ? systemd_pc.get_variable(pkgconfig: 'sysusersdir') : prefix / 'lib' / 'sysusers.d'
tmpfilesdir = systemd_pc.found() \
    ? systemd_pc.get_variable(pkgconfig: 'tmpfilesdir') : prefix / 'lib' / 'tmpfiles.d'
udevdir = udev_pc.found() \
    ? udev_pc.get_variable(pkgconfig: 'udevdir') : prefix / 'lib' / 'udev'
udevrulesdir = udevdir / 'rules.d'

unit_conf = configuration_data()
unit_conf.set('sbindir', prefix / get_option('sbindir'))
accelcald_service = configure_file(
    input: 'accelcald.service.in',
    output: 'accelcald.service',
    configuration: unit_conf,
    install_dir: systemdsystemunitdir)
install_data('accelcald.socket', install_dir: systemdsystemunitdir)

install_data('60-accelcal.rules', install_dir: udevrulesdir)
# RUN+= of the rule: a program named without a path is looked for in udevdir.
install_data('accelcal-iio-permissions', install_dir: udevdir, install_mode: 'rwxr-xr-x')
install_data('sysusers.conf', install_dir: sysusersdir, rename: 'accelcal.conf')
install_data('tmpfiles.conf', install_dir: tmpfilesdir, rename: 'accelcal.conf')

install_data('io.accelcal.Calibrator1.conf', install_dir: datadir / 'dbus-1' / 'system.d')
install_data('io.accelcal.Calibrator1.service',
    install_dir: datadir / 'dbus-1' / 'system-services')
install_data('io.accelcal.Calibrator1.policy', install_dir: datadir / 'polkit-1' / 'actions')
# The bus engineer's introspection reference, for clients that generate code.
if fs.exists('io.accelcal.Calibrator1.xml')
    install_data('io.accelcal.Calibrator1.xml', install_dir: datadir / 'dbus-1' / 'interfaces')
endif

# The settings file, every line commented out.  The calibration store next to
# it is written at run time and never installed (a shipped one would become
# a conffile that dpkg protects against the daemon's own updates).
install_data('accelcald.conf', install_dir: sysconfdir / 'accelcal')

# accelcald.conf(5), the page of the file installed just above.
install_man(files('../docs/man/accelcald.conf.5'))
