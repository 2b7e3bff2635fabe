# bus_dep: the D-Bus face of accelcald on raw sd-bus: the Sensor and Wizard
# interfaces of /io/accelcal/Calibrator1, async polkit, named errors.
bus_sources = files(
    'bus_error.cpp',
    'bus_message.cpp',
    'bus_service.cpp',
    'device_state.cpp',
    'emit.cpp',
    'object_registration.cpp',
    'polkit.cpp',
    'property_table.cpp',
    'sender.cpp',
    'sensor_object.cpp',
    'sensor_properties.cpp',
    'start_options.cpp',
    'wizard_object.cpp',
    'wizard_properties.cpp',
)

# The session layer below it; reading_dep for Reading (GetReading).
bus_deps = [base_dep, systemd_dep, fmt_dep, session_dep, reading_dep]

bus_lib = static_library('accel_bus', bus_sources,
    include_directories: daemon_incs, dependencies: bus_deps)
bus_dep = declare_dependency(link_with: bus_lib,
    include_directories: daemon_incs, dependencies: bus_deps)
