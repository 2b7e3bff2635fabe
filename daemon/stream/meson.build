# The readings socket: the wire protocol and per-client session logic (pure,
# no I/O) and the sd-event server that moves their bytes.
stream_sources = files(
    'client_session.cpp',
    'encoded_batch.cpp',
    'fd_budget.cpp',
    'listen_socket.cpp',
    'protocol.cpp',
    'stream_server.cpp',
)

stream_deps = [event_loop_dep, reading_dep, json_dep, fmt_dep]

stream_lib = static_library('accel_stream', stream_sources,
    include_directories: daemon_incs, dependencies: stream_deps)
stream_dep = declare_dependency(link_with: stream_lib,
    include_directories: daemon_incs, dependencies: stream_deps)
