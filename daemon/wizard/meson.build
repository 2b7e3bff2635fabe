# The calibration wizard: a pure state machine over raw samples.  The D-Bus
# service wraps it; tests drive it directly.
wizard_sources = files('calibration_wizard.cpp', 'gyro_pose.cpp')
wizard_deps = [capture_dep]

wizard_lib = static_library('accel_wizard', wizard_sources,
    include_directories: daemon_incs, dependencies: wizard_deps)
wizard_dep = declare_dependency(link_with: wizard_lib,
    include_directories: daemon_incs, dependencies: wizard_deps)
