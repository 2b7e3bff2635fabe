# The daemon as one piece (Daemon::create) with a scripted sample source:
# real readiness fds, a private dbus-daemon, the readings socket and a
# NOTIFY_SOCKET, one sd-event loop.  No emulator; 'integration' for the bus.
service_test = executable('service-daemon-test', 'daemon_test.cpp', 'scripted_source.cpp',
    include_directories: include_directories('../stream'),
    link_with: stream_test_util,
    dependencies: [service_dep, gtest_dep, json_dep])
test('service-daemon', service_test, suite: 'integration', timeout: 60,
    env: {'ACCELCAL_TEST_BUS_CONF': meson.project_source_root() / 'tests/bus/test-bus.conf'})

# One program for the folder's unit tests (the drift watch's trail, the idle
# policy on a real sd-event loop, the stderr stream libiio prints through).
test('service-unit',
    executable('service-unit-tests',
        'drift_trail_test.cpp',
        'idle_policy_test.cpp',
        'library_stderr_test.cpp',
        dependencies: [service_dep, gtest_dep]),
    suite: 'unit', protocol: 'gtest', timeout: 60)
