# commands/: the options and one cmd_*.cpp per subcommand, with the logic
# only they use (the run session, gravity choice, export, the thermal
# recording, its averaging and the thermal input table).  The top folder:
# it uses views/ and clients/.  main.cpp is the executable's own
# (tools/calib_wizard/meson.build), so that the tests link the library.
cli_commands_deps = [cli_views_dep, cli_clients_dep, cli11_dep, fmt_dep, json_dep, eigen_dep]
cli_commands_lib = static_library('cli_commands',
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
    'thermal_table.cpp',
    include_directories: cli_inc,
    dependencies: cli_commands_deps)
cli_commands_dep = declare_dependency(
    link_with: cli_commands_lib,
    include_directories: cli_inc,
    dependencies: cli_commands_deps)

cli_main = files('main.cpp')
