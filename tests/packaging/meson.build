# Packaging: conf/ checked with systemd-analyze, xmllint, dbus-daemon,
# systemd-sysusers/tmpfiles; and the Debian package built from the tracked
# tree, its contents checked, lintian run.
packaging_env = [
    'ACCELCAL_SOURCE_ROOT=' + meson.project_source_root(),
    'ACCELCAL_BUILD_ROOT=' + meson.project_build_root(),
    'PYTHONPATH=' + meson.current_source_dir(),
]

packaging_pytest = pytest_args + ['-rs']

test('packaging-conf', python3,
    args: packaging_pytest + [files('test_conf.py')],
    env: packaging_env,
    depends: accelcald, # the unit's LimitNOFILE= against its --max-clients
    suite: 'packaging',
    timeout: 120)

# The maintainer scripts' upgrade path (the store moved into its directory),
# run in a private mount namespace on a scratch /etc.
test('packaging-upgrade', python3,
    args: packaging_pytest + [files('test_upgrade.py')],
    env: packaging_env,
    suite: 'packaging',
    timeout: 120)

# The package build's test selection (debian/rules) leaves out exactly the
# real-data suite, and names nothing outside the source tree (the sanitized
# lane runs the unit and integration suites with ../shared hidden).
test('packaging-self-contained', python3,
    args: packaging_pytest + [files('test_self_contained.py')],
    env: packaging_env,
    suite: 'packaging',
    timeout: 120)

# debian/control's Build-Depends resolve for dpkg-buildpackage -a arm64/armhf.
test('packaging-cross-deps', python3,
    args: packaging_pytest + [files('test_cross_build_deps.py')],
    env: packaging_env,
    suite: 'packaging',
    timeout: 120)

# The .deb set, built once by dpkg-buildpackage (several minutes on two
# cores, so it runs alone; tests/packaging/conftest.py): the daemon and CLI
# packages' contents, scripts and lintian (test_package.py), and the client
# packages (libaccelcal0, libaccelcal-dev, python3-accelcal) installed and an
# application built against them (test_client_package.py; root for dpkg -i,
# and the stream harness).
test('packaging-deb', python3,
    args: packaging_pytest + [files('test_package.py', 'test_client_package.py')],
    env: packaging_env,
    depends: stream_harness,
    suite: 'packaging',
    is_parallel: false,
    timeout: 2400)
