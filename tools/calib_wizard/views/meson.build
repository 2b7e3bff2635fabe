# views/: what calib-wizard draws: the terminal (terminal, output, prompt),
# the run screen and its pose drawings and progress bars, the summaries, the
# error chart, the thermal table and the HTML report (report_*).
cli_sources += files(
    'calibration_view.cpp',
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
    'thermal_table.cpp',
)
