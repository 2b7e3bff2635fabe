# accelcald: the event loop that ties the sensor, the calibration, the
# readings socket and the D-Bus face together.
service_sources = files(
    'background_task.cpp',
    'calibration_state.cpp',
    'config_reload.cpp',
    'daemon.cpp',
    'daemon_metrics.cpp',
    'drift_trail.cpp',
    'drift_watch.cpp',
    'gyro_bias_watch.cpp',
    'idle_policy.cpp',
    'library_stderr.cpp',
    'offset_register_policy.cpp',
    'service_options.cpp',
    'source_runner.cpp',
)

# The library needs only the sample-source seam (sensor/sample_source.h): the
# source is injected into Daemon::create, so tests/service/ drives it with a
# scripted one.  The libiio implementation is linked into accelcald alone.
service_deps = [bus_dep, metrics_dep, session_dep, store_dep, stream_dep, drift_dep, fit_dep, systemd_dep, cli11_dep,
                fmt_dep, threads_dep]

service_lib = static_library('accel_service', service_sources,
    include_directories: [daemon_inc, config_inc],
    dependencies: service_deps)

service_dep = declare_dependency(
    link_with: service_lib,
    include_directories: [daemon_inc, config_inc],
    dependencies: service_deps)

accelcald = executable('accelcald', 'main.cpp',
    dependencies: [service_dep, sensor_dep],
    install: true,
    install_dir: get_option('sbindir'))
