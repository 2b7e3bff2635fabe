# store_dep: the calibration store (/etc/accelcal/calibration.conf) and the
# daemon configuration (/etc/accelcal/accelcald.conf).
store_sources = files(
    'calibration_store.cpp',
    'file_io.cpp',
    'ini_document.cpp',
    'daemon_config.cpp',
)

store_lib = static_library('accel_store', store_sources,
    include_directories: [daemon_inc, config_inc],
    dependencies: [base_dep, fit_dep, inih_dep, eigen_dep])

store_dep = declare_dependency(
    link_with: store_lib,
    include_directories: [daemon_inc, config_inc],
    dependencies: [base_dep, fit_dep, inih_dep, eigen_dep])
