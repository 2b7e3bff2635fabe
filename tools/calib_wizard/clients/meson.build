# clients/: calib-wizard's ends of the daemon: D-Bus (bus_client, the bus's
# errors as exit codes in exit_code.h), the readings socket through
# libaccelcal (readings_client) and a{sv} replies as JSON (vardict).
cli_sources += files(
    'bus_client.cpp',
    'readings_client.cpp',
    'vardict.cpp',
)
