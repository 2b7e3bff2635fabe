# calib-wizard: everything but main() is in static libraries, so that the
# unit tests in tests/cli/ link the same parsing and rendering code.
# One folder, one static library (HACKING.md, "The map"), lowest first: each
# folder's meson.build names its sources and declares cli_<folder>_lib and
# cli_<folder>_dep, which passes its dependencies on.  A folder uses only the
# folders above it here; headers are included by folder ("views/summary.h"),
# and tests/cli/test_layering.py fails on an include that points upward.
cli_inc = [include_directories('.'), config_inc]
subdir('clients')   # cli_clients_dep: D-Bus, the readings socket (libaccelcal), exit codes
subdir('views')     # cli_views_dep: terminal rendering, summaries, charts, the HTML report
subdir('commands')  # cli_commands_dep: options, one cmd_*.cpp per subcommand; main.cpp

calib_wizard = executable('calib-wizard', cli_main,
    dependencies: [cli_commands_dep],
    install: true)
