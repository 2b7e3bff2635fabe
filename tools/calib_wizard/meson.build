# calib-wizard: everything but main() is a static library, so that the unit
# tests in tests/cli/ link the same parsing and rendering code.
# One folder per role (HACKING.md, "The map"), each naming its sources in its
# own meson.build; headers are included by folder ("views/summary.h").  The
# commands use the views and clients; views take the commands' Options and
# check results, and readings_client prints through views/output.h.
cli_sources = []
subdir('clients')   # D-Bus, the readings socket (libaccelcal), exit codes
subdir('views')     # terminal rendering, summaries, charts, the HTML report
subdir('commands')  # main(), options, one cmd_*.cpp per subcommand

# Only the daemon's public surface (daemon/meson.build, README "Layout"):
# api.h for names, base/, capture/ and fit/ for the offline `fit`.
cli_deps = [public_dep, libaccelcal_static_dep, fmt_dep, json_dep, cli11_dep, systemd_dep, eigen_dep]

cli_lib = static_library('calib_wizard', cli_sources,
    include_directories: [config_inc],
    dependencies: cli_deps)

cli_dep = declare_dependency(
    link_with: cli_lib,
    include_directories: [include_directories('.'), config_inc],
    dependencies: cli_deps)

calib_wizard = executable('calib-wizard', cli_main,
    dependencies: [cli_dep],
    install: true)
