# The daemon's code is split into small libraries, one folder each, so that
# the daemon, calib-wizard and every test link exactly the code they need and
# no source is compiled twice.  Order matters: a folder may only use the
# dependencies of folders above it.
daemon_inc = include_directories('.')

subdir('base')      # base_dep:    Result/Error, logging, fds, number formatting
subdir('fit')       # fit_dep:     the calibration model and its fit (pure maths)
subdir('capture')   # capture_dep: capture files, recordings, screening, pose design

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
subdir('wizard')    # wizard_dep:  the nine-position wizard state machine (pure)
subdir('store')     # store_dep:   calibration store and daemon configuration
subdir('sensor')    # sensor_dep:  the sample-source seam and its libiio implementation
subdir('stream')    # stream_dep:  readings-socket protocol and server
subdir('session')   # session_dep: the calibration session (wizard, owner, save, record)
subdir('bus')       # bus_dep:     sd-bus service, polkit
subdir('service')   # accelcald:   the event loop that ties it together
