base_sources = files(
    'log.cpp',
    'number_format.cpp',
    'text_escape.cpp',
)

base_lib = static_library('accel_base', base_sources,
    include_directories: [daemon_inc, config_inc],
    dependencies: [fmt_dep])

base_dep = declare_dependency(
    link_with: base_lib,
    include_directories: [daemon_inc, config_inc],
    dependencies: [fmt_dep])

# The event-loop helpers (guard_callback.h, sd_ptr.h) are headers for every
# folder that runs on sd-event or sd-bus: stream/, bus/, service/, tools/.
# sd_ptr.h needs libsystemd's headers, which those folders already use.
event_loop_dep = declare_dependency(dependencies: [base_dep, systemd_dep])
