# clients/: calib-wizard's ends of the daemon: D-Bus (bus_client, the bus's
# errors as exit codes in exit_code.h), the readings socket through
# libaccelcal (readings_client), a{sv} replies as JSON (vardict) and the
# members of a JSON reply (json_field.h).  The lowest folder: it includes
# only the daemon's public surface (daemon/meson.build, README "Layout").
cli_clients_deps = [public_dep, libaccelcal_static_dep, fmt_dep, json_dep, systemd_dep]
cli_clients_lib = static_library('cli_clients',
    'bus_client.cpp',
    'readings_client.cpp',
    'vardict.cpp',
    include_directories: cli_inc,
    dependencies: cli_clients_deps)
cli_clients_dep = declare_dependency(
    link_with: cli_clients_lib,
    include_directories: cli_inc,
    dependencies: cli_clients_deps)
