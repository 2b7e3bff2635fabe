# Readings socket: pure protocol/session tests, in-process server tests with
# real sockets, process-level tests (pytest) against stream-harness, and
# the benchmark (the example clients are tests/client's).

# One program for the folder's unit tests: GoogleTest and the stream code are
# compiled once per eight files (a unity build) instead of once per file.
# The server's tests use real sockets in one process: still 'unit' (fast, no
# emulator, no other process).
stream_test_util = static_library('stream-test-util', 'stream_test_util.cpp',
    dependencies: [stream_dep, systemd_dep, json_dep])
test('stream-unit',
    executable('stream-unit-tests',
        'client_session_test.cpp',
        'line_reader_test.cpp',
        'output_queue_test.cpp',
        'protocol_test.cpp',
        'stream_server_test.cpp',
        link_with: stream_test_util,
        dependencies: [stream_dep, gtest_dep]),
    suite: 'unit', protocol: 'gtest', timeout: 120)

stream_harness = executable('stream-harness', 'stream_harness.cpp',
    dependencies: [stream_dep, cli11_dep])

test('stream-socket', python3,
    args: ['-m', 'pytest', '-q', '-p', 'no:cacheprovider', files('test_stream_socket.py')],
    suite: 'integration', timeout: 300,
    workdir: meson.current_source_dir(),
    depends: [stream_harness],
    env: {
        'PYTHONDONTWRITEBYTECODE': '1',
        'STREAM_HARNESS': stream_harness.full_path(),
    })

# `meson test --benchmark --suite stream` (figures in docs/benchmarks.md).
stream_bench = executable('stream-bench', 'stream_bench.cpp',
    dependencies: [cli11_dep, fmt_dep, dependency('threads')])
# accelcald publishes once per libiio refill of rate/25 samples (40 at 1 kHz,
# 2 at 50 Hz); batch 1 is the worst case of one publish() per sample.
foreach b : [['1khz-64-clients-batch40', ['--rate', '1000', '--clients', '64', '--batch', '40']],
             ['1khz-64-clients-batch40-fifo', ['--rate', '1000', '--clients', '64', '--batch', '40', '--realtime']],
             ['1khz-64-clients-batch1', ['--rate', '1000', '--clients', '64', '--batch', '1']],
             ['1khz-64-clients-batch1-fifo', ['--rate', '1000', '--clients', '64', '--batch', '1', '--realtime']],
             ['50hz-1-client-batch2', ['--rate', '50', '--clients', '1', '--batch', '2']],
             ['50hz-1-client-batch1', ['--rate', '50', '--clients', '1', '--batch', '1']],
             ['50hz-0-clients-batch1', ['--rate', '50', '--clients', '0', '--batch', '1']]]
    benchmark('stream-' + b[0], stream_bench,
        args: ['--harness', stream_harness.full_path(), '--seconds', '20'] + b[1],
        depends: stream_harness, suite: 'stream', timeout: 120)
endforeach

# End to end with the real daemon on the emulated MPU6050 at 1 kHz.
test('stream-daemon', emulated_mpu6050,
    args: ['--rate', '1000', '--', find_program('/usr/bin/python3', 'python3').full_path(),
           '-m', 'pytest', '-q', '-p', 'no:cacheprovider', files('test_stream_daemon.py')],
    env: {'PYTHONDONTWRITEBYTECODE': '1', 'ACCELCALD': accelcald.full_path()},
    depends: accelcald, suite: 'integration', timeout: 300)
# The gyro on the socket (issue 24): a stored bias, JSON and binary records.
test('stream-gyro', emulated_mpu6050,
    args: ['--', find_program('/usr/bin/python3', 'python3').full_path(),
           '-m', 'pytest', '-q', '-p', 'no:cacheprovider', files('test_stream_gyro.py')],
    env: {'PYTHONDONTWRITEBYTECODE': '1', 'ACCELCALD': accelcald.full_path()},
    depends: accelcald, suite: 'integration', timeout: 120)
foreach b : [['1000', '64', ''], ['1000', '0', ''], ['50', '1', ''],
             ['1000', '1', 'calibrated']]
    benchmark('stream-accelcald-@0@hz-@1@-clients@2@'.format(b[0], b[1],
                                                           b[2] == '' ? '' : '-' + b[2]),
        emulated_mpu6050,
        args: ['--rate', b[0], '--', python3.full_path(), files('bench_daemon.py'),
               accelcald.full_path(), stream_bench.full_path(), b[0], b[1], '20', b[2]],
        depends: [accelcald, stream_bench], suite: 'stream', timeout: 120)
endforeach
# End to end, sample time to client, with per-client latency (issue 17), the
# idle daemon and iio_readdev in the same run (docs/benchmarks.md, "latency").
foreach r : ['1000', '200']
    benchmark('stream-latency-@0@hz'.format(r), emulated_mpu6050,
        args: ['--rate', r, '--', python3.full_path(), files('bench_latency.py'),
               accelcald.full_path(), stream_bench.full_path(), r, '20'],
        depends: [accelcald, stream_bench], suite: 'stream', timeout: 600)
endforeach
