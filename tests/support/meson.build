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
