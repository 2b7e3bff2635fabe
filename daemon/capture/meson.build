# Capture files and recordings, still detection, screening, pose design and
# the offline calibration pipeline.  Pure code: no I/O beyond reading files.
capture_sources = files(
    'calibrate.cpp',
    'capture_file.cpp',
    'capture_json.cpp',
    'pose_design.cpp',
    'recording.cpp',
    'report_json.cpp',
    'screening.cpp',
    'still_detector.cpp',
    'temperature_trend.cpp',
)

capture_deps = [base_dep, fit_dep, json_dep, fmt_dep]
