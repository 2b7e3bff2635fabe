# views/: what calib-wizard draws: the terminal (terminal, output, prompt),
# the run screen and its pose drawings and progress bars, the summaries,
# check's orientations, the error chart, the thermal report and the HTML
# report (report_*).  Above clients/ (exit codes, JSON members).
cli_views_deps = [cli_clients_dep, fmt_dep, json_dep, eigen_dep]
cli_views_lib = static_library('cli_views',
    'calibration_view.cpp',
    'check_view.cpp',
    'error_chart.cpp',
    'gyro_summary.cpp',
    'output.cpp',
    'pose_drawing.cpp',
    'progress_bar.cpp',
    'prompt.cpp',
    'report_document.cpp',
    'report_model.cpp',
    'report_plots.cpp',
    'report_svg.cpp',
    'run_screen.cpp',
    'summary.cpp',
    'terminal.cpp',
    'thermal_report.cpp',
    include_directories: cli_inc,
    dependencies: cli_views_deps)
cli_views_dep = declare_dependency(
    link_with: cli_views_lib,
    include_directories: cli_inc,
    dependencies: cli_views_deps)
