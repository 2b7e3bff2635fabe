# Capture files and recordings, still detection, screening, pose design and
# the offline calibration pipeline.  Pure code: no I/O beyond reading files.
capture_sources = files(
    'calibrate.cpp',
    'capture_file.cpp',
    'capture_json.cpp',
    'gyro_recording.cpp',
    'noise_recording.cpp',
    'pose_design.cpp',
    'pose_samples.cpp',
    'recording.cpp',
    'report_json.cpp',
    'screening.cpp',
    'still_detector.cpp',
    'temperature_trend.cpp',
    'text_rows.cpp',
)

capture_deps = [base_dep, fit_dep, json_dep, fmt_dep]

capture_lib = static_library('accel_capture', capture_sources, dependencies: capture_deps, kwargs: daemon_lib)
capture_dep = declare_dependency(link_with: capture_lib, dependencies: capture_deps, kwargs: daemon_lib)
