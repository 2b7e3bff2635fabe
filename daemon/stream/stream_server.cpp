// SPDX-License-Identifier: LGPL-2.1-or-later
#include "stream/stream_server.h"

#include <cerrno>

namespace accel {

// Interim: the header lands first so that the daemon can integrate; the
// server follows in the next commits.
class StreamServer::Private {
public:
    std::string path;
};

StreamServer::StreamServer(std::unique_ptr<Private> d) : d_(std::move(d)) {
}
StreamServer::~StreamServer() = default;

Result<std::unique_ptr<StreamServer>> StreamServer::create(sd_event*, const StreamOptions&) {
    return fail(-ENOSYS, "Failed to create the readings socket: not implemented yet");
}

void StreamServer::setInfo(const StreamInfo&) {
}
void StreamServer::publish(std::span<const Reading>) {
}
size_t StreamServer::clientCount() const {
    return 0;
}
StreamStats StreamServer::stats() const {
    return {};
}
const std::string& StreamServer::path() const {
    return d_->path;
}

} // namespace accel
