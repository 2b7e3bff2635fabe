# Readings socket: pure protocol/session tests, in-process server tests with
# real sockets, process-level tests (pytest) against stream-harness, the
# example clients, and the benchmark.
foreach name : ['protocol', 'line_reader', 'client_session']
    exe = executable('stream-' + name.replace('_', '-') + '-test', name + '_test.cpp',
        dependencies: [stream_dep, gtest_dep])
    test('stream-' + name.replace('_', '-'), exe, suite: 'unit')
endforeach
