# calib-wizard: everything but main() is a static library, so that the unit
# tests in tests/cli/ link the same parsing and rendering code.
cli_sources = files(
    'bus_client.cpp',
    'calibration_export.cpp',
    'calibration_view.cpp',
    'cmd_check.cpp',
    'cmd_export.cpp',
    'cmd_fit.cpp',
    'cmd_history.cpp',
    'cmd_noise.cpp',
    'cmd_report.cpp',
    'cmd_show.cpp',
    'cmd_status.cpp',
    'cmd_thermal.cpp',
    'cmd_watch.cpp',
    'error_chart.cpp',
    'options.cpp',
    'output.cpp',
    'gravity_choice.cpp',
    'gyro_summary.cpp',
    'pose_drawing.cpp',
    'progress_bar.cpp',
    'prompt.cpp',
    'readings_client.cpp',
    'report_document.cpp',
    'report_model.cpp',
    'report_plots.cpp',
    'report_svg.cpp',
    'run_screen.cpp',
    'run_session.cpp',
    'summary.cpp',
    'terminal.cpp',
    'thermal_averager.cpp',
    'thermal_offline.cpp',
    'thermal_recording.cpp',
    'thermal_report.cpp',
    'thermal_table.cpp',
    'vardict.cpp',
)

# Only the daemon's public surface (daemon/meson.build, README "Layout"):
# api.h for names, capture/ and fit/ for the offline `fit`.
cli_deps = [public_dep, libaccelcal_static_dep, fmt_dep, json_dep, cli11_dep, systemd_dep, eigen_dep]

cli_lib = static_library('calib_wizard', cli_sources,
    include_directories: [config_inc],
    dependencies: cli_deps)

cli_dep = declare_dependency(
    link_with: cli_lib,
    include_directories: [include_directories('.'), config_inc],
    dependencies: cli_deps)

calib_wizard = executable('calib-wizard', 'main.cpp',
    dependencies: [cli_dep],
    install: true)
