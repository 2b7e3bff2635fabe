# session_dep: the calibration session: one wizard at a time, its owner, its
# samples, the save of its result and the record that is stored.  Pure domain
# code (no bus, no loop, no clock but the record's time stamp), under the
# D-Bus layer, which only translates calls, properties and signals.
session_sources = files(
    'calibration_record.cpp',
    'calibration_session.cpp',
    'gyro_bias.cpp',
    'gyro_scale.cpp',
    'start_request.cpp',
)

session_deps = [base_dep, fmt_dep, json_dep, wizard_dep, store_dep]

session_lib = static_library('accel_session', session_sources, dependencies: session_deps, kwargs: daemon_lib)
session_dep = declare_dependency(link_with: session_lib, dependencies: session_deps, kwargs: daemon_lib)
