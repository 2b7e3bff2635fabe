base_sources = files(
    'log.cpp',
    'number_format.cpp',
)

base_lib = static_library('accel_base', base_sources,
    include_directories: [daemon_inc, config_inc],
    dependencies: [fmt_dep])

base_dep = declare_dependency(
    link_with: base_lib,
    include_directories: [daemon_inc, config_inc],
    dependencies: [fmt_dep])
