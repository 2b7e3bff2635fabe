# The daemon's code is split into small libraries, one folder each, so that
# the daemon, calib-wizard and every test link exactly the code they need and
# no source is compiled twice.
daemon_inc = include_directories('.')
# What every library of daemon/ compiles with and passes on.
daemon_incs = [daemon_inc, config_inc]
# Each folder's static_library() and declare_dependency() take it as
# `kwargs: daemon_lib`, so that it is said once.
daemon_lib = {'include_directories': daemon_incs}

# One folder, one static library: each folder's meson.build names its
# sources and their dependencies and declares <library>_lib and
# <library>_dep, which passes those dependencies on to whatever links it.
# Order matters: a folder may only use the libraries of folders above it.
subdir('base')      # base_dep: Result/Error, logging, escaping, numbers; event_loop_dep
subdir('fit')       # fit_dep: the calibration model and its fit (pure maths)
subdir('capture')   # capture_dep: capture files, recordings, screening, pose design
subdir('wizard')    # wizard_dep: the nine-position wizard state machine (pure)
subdir('store')     # store_dep: calibration store and daemon configuration
subdir('sensor')    # reading_dep: Reading and its correction; sensor_dep: the libiio sources
subdir('drift')     # drift_dep: the drift watch over the natural still periods (pure)
subdir('stream')    # stream_dep: readings-socket protocol and server
subdir('session')   # session_dep: the calibration session (wizard, owner, save, record)
subdir('bus')       # bus_dep: sd-bus service, polkit
subdir('metrics')   # metrics_dep: the state as Prometheus text for node exporter

# The public surface: what tools/ (calib-wizard) may include, as libcamera
# splits include/libcamera from its internal/ headers (the client library,
# lib/, is plain C and shares only include/accelcal/wire.h with the
# daemon).  daemon/public/ holds one link per public header, the listed set
# that calib-wizard uses and what those include: api.h (the names on the
# bus and the socket), eight headers of base/ (Result, Error, enum names,
# units, escaping, numbers, file reads, fds), the offline calibration pipeline's headers
# of fit/ and capture/ (pure), and store/'s calibration file and its history
# (one parser of the store's format, which calib-wizard report reads
# offline).  Everything else is the daemon's own; a tool
# that includes it does not compile, because daemon/ itself is not on its
# include path.  A new public header is a new link there, on purpose.
public_inc = include_directories('public')
public_dep = declare_dependency(
    link_with: [store_lib, capture_lib, fit_lib, base_lib],
    include_directories: [public_inc],
    dependencies: [eigen_dep, json_dep, fmt_dep, wire_dep, inih_c_dep])

subdir('service')   # accelcald: the event loop that ties it together
