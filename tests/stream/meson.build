# Readings socket: pure protocol/session tests, in-process server tests with
# real sockets, process-level tests (pytest) against stream-harness, the
# example clients, and the benchmark.
foreach name : ['protocol', 'line_reader', 'client_session']
    exe = executable('stream-' + name.replace('_', '-') + '-test', name + '_test.cpp',
        dependencies: [stream_dep, gtest_dep])
    test('stream-' + name.replace('_', '-'), exe, suite: 'unit')
endforeach

stream_test_util = static_library('stream-test-util', 'stream_test_util.cpp',
    dependencies: [base_dep, systemd_dep, json_dep])
stream_server_test = executable('stream-server-test', 'stream_server_test.cpp',
    link_with: stream_test_util,
    dependencies: [stream_dep, gtest_dep])
# Real sockets in one process: 'unit' (fast, no emulator, no other process).
test('stream-server', stream_server_test, suite: 'unit', timeout: 120)
