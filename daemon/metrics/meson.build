# accelcald's metrics for Prometheus (node exporter's textfile collector):
# a snapshot of the daemon's state formatted as the text exposition format
# (pure), the atomic write of the file into a checked directory, and the
# sd-event timer that does it every few seconds.  docs/metrics.md.
metrics_sources = files(
    'drift_axes.cpp',
    'metrics_exporter.cpp',
    'metrics_file.cpp',
    'metrics_text.cpp',
    'start_count.cpp',
)

metrics_deps = [base_dep, event_loop_dep, fmt_dep]

metrics_lib = static_library('accel_metrics', metrics_sources, dependencies: metrics_deps, kwargs: daemon_lib)
metrics_dep = declare_dependency(link_with: metrics_lib, dependencies: metrics_deps, kwargs: daemon_lib)
