# Capture files and recordings, still detection, screening, pose design and
# the offline calibration pipeline.  Pure code: no I/O beyond reading files.
capture_sources = files(
    'pose_design.cpp',
)

capture_deps = [base_dep, eigen_dep, json_dep, fmt_dep]
if is_variable('fit_dep')
    capture_deps += fit_dep
endif

capture_lib = static_library('accel_capture', capture_sources,
    include_directories: [daemon_inc, config_inc],
    dependencies: capture_deps)

capture_dep = declare_dependency(
    link_with: capture_lib,
    include_directories: [daemon_inc, config_inc],
    dependencies: capture_deps)
