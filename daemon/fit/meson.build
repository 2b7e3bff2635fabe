# The calibration model and its fit: pure maths on Eigen, no I/O.
fit_sources = files(
    'gravity.cpp',
    'model.cpp',
)

fit_lib = static_library('accel_fit', fit_sources,
    include_directories: [daemon_inc, config_inc],
    dependencies: [base_dep, eigen_dep])

fit_dep = declare_dependency(
    link_with: fit_lib,
    include_directories: [daemon_inc, config_inc],
    dependencies: [base_dep, eigen_dep])
