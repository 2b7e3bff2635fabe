# commands/: main(), the options and one cmd_*.cpp per subcommand, with the
# logic only they use (the run session, gravity choice, export, the thermal
# recording and its averaging).
cli_sources += files(
    'calibration_export.cpp',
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
    'gravity_choice.cpp',
    'options.cpp',
    'run_session.cpp',
    'thermal_averager.cpp',
    'thermal_offline.cpp',
    'thermal_recording.cpp',
)

cli_main = files('main.cpp')
