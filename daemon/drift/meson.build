# The drift watch: |a| - g of the board's natural rests, per orientation,
# against the calibration in use (and, opt-in, a refined offset), and the
# gyro's bias over the same rests.  Pure code fed corrected readings: the
# service wires it beside the stream and the session.
drift_sources = files(
    'drift_estimator.cpp',
    'gyro_bias_estimator.cpp',
    'offset_refinement.cpp',
)

drift_deps = [base_dep, fit_dep, capture_dep, reading_dep, eigen_dep, fmt_dep]

drift_lib = static_library('accel_drift', drift_sources, dependencies: drift_deps, kwargs: daemon_lib)
drift_dep = declare_dependency(link_with: drift_lib, dependencies: drift_deps, kwargs: daemon_lib)
