# The daemon's code is split into small libraries, one folder each, so that
# the daemon, calib-wizard and every test link exactly the code they need and
# no source is compiled twice.
daemon_inc = include_directories('.')

# Each folder's meson.build names its sources and the dependencies they use
# (<library>_sources, <library>_deps); this loop makes every library the same
# way: a static library, and <library>_dep, which passes those dependencies on
# to whatever links it.  Order matters: a folder may only use the libraries
# of folders above it.
foreach folder : [
        ['base', ['base']],         # Result/Error, logging, escaping, numbers; event-loop helpers
        ['fit', ['fit']],           # the calibration model and its fit (pure maths)
        ['capture', ['capture']],   # capture files, recordings, screening, pose design
        ['wizard', ['wizard']],     # the nine-position wizard state machine (pure)
        ['store', ['store']],       # calibration store and daemon configuration
        ['sensor', ['reading', 'sensor']], # Reading and its correction; the libiio sources
        ['drift', ['drift']],       # the drift watch over the natural still periods (pure)
        ['stream', ['stream']],     # readings-socket protocol and server
        ['session', ['session']],   # the calibration session (wizard, owner, save, record)
        ['bus', ['bus']],           # sd-bus service, polkit
    ]
    subdir(folder[0])
    foreach name : folder[1]
        deps = get_variable(name + '_deps')
        lib = static_library('accel_' + name, get_variable(name + '_sources'),
            include_directories: [daemon_inc, config_inc],
            dependencies: deps)
        set_variable(name + '_lib', lib)
        set_variable(name + '_dep', declare_dependency(
            link_with: lib,
            include_directories: [daemon_inc, config_inc],
            dependencies: deps))
    endforeach
endforeach

# The public surface: what tools/ (calib-wizard) and the coming client
# library may include, as libcamera splits include/libcamera from its
# internal/ headers.  daemon/public/ holds links to exactly the public parts:
# api.h (the names on the bus and the socket), base/ (Result, Error, logging),
# fit/ and capture/ (the offline calibration pipeline, pure).  Everything
# else (wizard, session, store, sensor, stream, bus, service) is the daemon's
# own; a tool that includes it does not compile, because daemon/ itself is
# not on its include path.
public_inc = include_directories('public')
public_dep = declare_dependency(
    link_with: [capture_lib, fit_lib, base_lib],
    include_directories: [public_inc],
    dependencies: [eigen_dep, json_dep, fmt_dep])

subdir('service')   # accelcald: the event loop that ties it together
