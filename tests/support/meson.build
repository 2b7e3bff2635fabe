# Shared test support: a simulated MPU6050, held-out error metrics and the
# geometric pose designs, for the unit tests of every area.  Headers are
# included as "support/<name>.h".
test_support_lib = static_library('accel_test_support',
    files('held_out.cpp', 'pose_designs.cpp', 'simulated_mpu6050.cpp'),
    include_directories: [include_directories('..'), daemon_inc],
    dependencies: [fit_dep])

test_support_dep = declare_dependency(
    link_with: test_support_lib,
    include_directories: include_directories('..'),
    dependencies: [fit_dep])

# reachable.py: what a test runs as another user, from any clone (a clone
# under /root is out of other users' reach).  Root: it runs as 'nobody'.
test('support-reachable', find_program('/usr/bin/python3', 'python3'),
    args: pytest_args + [files('test_reachable.py')],
    env: pytest_env,
    workdir: meson.current_source_dir(),
    suite: 'integration', timeout: 60)

# The plugin that splits long integration modules into shards (tests/meson.build).
test('support-pytest-shard', find_program('/usr/bin/python3', 'python3'),
    args: pytest_args + [files('test_pytest_shard.py')],
    env: pytest_env,
    suite: 'unit', timeout: 60)
