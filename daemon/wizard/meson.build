# The calibration wizard: a pure state machine over raw samples.  The D-Bus
# service wraps it; tests drive it directly.
wizard_sources = files('calibration_wizard.cpp')
wizard_deps = [capture_dep]
