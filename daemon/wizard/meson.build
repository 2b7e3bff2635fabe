# The calibration wizard: a pure state machine over raw samples.  The D-Bus
# service wraps it; tests drive it directly.
wizard_sources = files()

wizard_dep = declare_dependency(
    include_directories: [daemon_inc, config_inc],
    dependencies: [capture_dep])
