# The calibration wizard: a pure state machine over raw samples.  The D-Bus
# service wraps it; tests drive it directly.
wizard_lib = static_library('accel_wizard', files('calibration_wizard.cpp'),
    include_directories: [daemon_inc, config_inc],
    dependencies: [capture_dep])

wizard_dep = declare_dependency(
    link_with: wizard_lib,
    include_directories: [daemon_inc, config_inc],
    dependencies: [capture_dep])
