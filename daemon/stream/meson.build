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
