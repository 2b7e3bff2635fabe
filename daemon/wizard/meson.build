# The calibration wizard: a pure state machine over raw samples.  The D-Bus
# service wraps it; tests drive it directly.
wizard_sources = files('calibration_wizard.cpp', 'gyro_moves.cpp', 'gyro_pose.cpp')
wizard_deps = [capture_dep]

wizard_lib = static_library('accel_wizard', wizard_sources, dependencies: wizard_deps, kwargs: daemon_lib)
wizard_dep = declare_dependency(link_with: wizard_lib, dependencies: wizard_deps, kwargs: daemon_lib)
