# store_dep: the calibration store (/etc/accelcal/calibration/calibration.conf) and the
# daemon configuration (/etc/accelcal/accelcald.conf).

# ini_document.cpp uses inih's C parser directly (INIReader's map loses the
# line numbers and order that error messages need).
inih_c_dep = dependency('inih', version: '>= 55')

store_sources = files(
    'calibration_history.cpp',
    'calibration_store.cpp',
    'gyro_calibration.cpp',
    'hardware_offsets.cpp',
    'daemon_config.cpp',
    'file_io.cpp',
    'ini_document.cpp',
)

store_deps = [base_dep, fit_dep, inih_c_dep, eigen_dep]

store_lib = static_library('accel_store', store_sources, dependencies: store_deps, kwargs: daemon_lib)
store_dep = declare_dependency(link_with: store_lib, dependencies: store_deps, kwargs: daemon_lib)
