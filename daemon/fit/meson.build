# The calibration model and its fit: pure maths on Eigen, no I/O.
fit_sources = files(
    'allan.cpp',
    'design.cpp',
    'ellipsoid_start.cpp',
    'fit.cpp',
    'gravity.cpp',
    'gyro_fit.cpp',
    'leave_one_out.cpp',
    'levenberg_marquardt.cpp',
    'model.cpp',
    'plausibility.cpp',
    'residual.cpp',
    'six_position.cpp',
    'thermal.cpp',
    'thermal_envelope.cpp',
)

fit_deps = [base_dep, eigen_dep, fmt_dep]

fit_lib = static_library('accel_fit', fit_sources, dependencies: fit_deps, kwargs: daemon_lib)
fit_dep = declare_dependency(link_with: fit_lib, dependencies: fit_deps, kwargs: daemon_lib)
