base_sources = files(
    'file_read.cpp',
    'log.cpp',
    'number_format.cpp',
    'text_escape.cpp',
    'units.cpp',
)

base_deps = [fmt_dep, wire_dep]

# The event-loop helpers (guard_callback.h, sd_ptr.h) are headers for every
# folder that runs on sd-event or sd-bus: stream/, bus/, service/, tools/.
# sd_ptr.h needs libsystemd's headers; what they log with is base_dep's.
event_loop_dep = declare_dependency(
    include_directories: [daemon_inc, config_inc],
    dependencies: [systemd_dep])

base_lib = static_library('accel_base', base_sources, dependencies: base_deps, kwargs: daemon_lib)
base_dep = declare_dependency(link_with: base_lib, dependencies: base_deps, kwargs: daemon_lib)
