// SPDX-License-Identifier: LGPL-2.1-or-later
#include "stream/stream_server.h"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <vector>

#include <sys/socket.h>
#include <systemd/sd-event.h>
#include <unistd.h>

#include "base/guard_callback.h"
#include "base/log.h"
#include "base/sd_ptr.h"
#include "base/unique_fd.h"
#include "stream/client_session.h"
#include "stream/encoded_batch.h"
#include "stream/fd_budget.h"
#include "stream/listen_socket.h"
#include "stream/protocol.h"

namespace accel {

using stream::ClientSession;

namespace {

// A client's input is read in chunks of this size, at most kReadsPerWakeup
// times per wakeup, so one chatty client cannot monopolise the loop.
constexpr size_t kReadChunk = 16 * 1024;
constexpr int kReadsPerWakeup = 4;
constexpr int kAcceptsPerWakeup = 32;

uint64_t sweepIntervalUs(uint64_t stallTimeoutUs) {
    return std::clamp<uint64_t>(stallTimeoutUs / 4, 10'000, 1'000'000);
}

} // namespace

struct StreamClient {
    StreamServer::Private* server = nullptr;
    uint64_t id = 0;
    UniqueFd fd;
    SdEventSourcePtr source;
    ClientSession session;
    uint32_t events = EPOLLIN;
    bool inputClosed = false;
    bool idle = true;                  // nothing queued after the last flush
    uint64_t progressUs = 0;           // last time output moved (or started waiting)
    const char* closeReason = nullptr; // set: to be removed
    bool cutOff = false;               // the server's decision, not the client's
    size_t heldSamples = 0;            // sensor samples since its oldest unsent reading
    uint64_t holdDeadlineUs = 0;       // held readings go out by then, whatever comes

    StreamClient(const stream::SessionLimits& limits, const StreamInfo& info)
        : session(limits, info) {}
};

class StreamServer::Private {
public:
    Private(sd_event* event, const StreamOptions& options) : event_(event), options_(options) {
        info_.defaultLatencyMs = options.defaultLatencyMs;
    }
    ~Private();

    Result<void> start();
    void setInfo(const StreamInfo& info);
    void publish(std::span<const Reading> readings);

    const StreamInfo& info() const { return info_; }
    size_t clientCount() const { return clients_.size(); }
    const StreamStats& stats() const { return stats_; }
    const std::string& path() const { return path_; }
    double refillLatencyMs() const;
    void setDemandListener(std::function<void()> listener) {
        demandListener_ = std::move(listener);
    }

private:
    static int onListenReady(sd_event_source*, int fd, uint32_t revents, void* userdata) noexcept;
    static int onClientReady(sd_event_source*, int fd, uint32_t revents, void* userdata) noexcept;
    static int onSweep(sd_event_source*, uint64_t usec, void* userdata) noexcept;
    static int onHoldExpired(sd_event_source*, uint64_t usec, void* userdata) noexcept;
    void armHoldTimer();
    void armSweep();

    void acceptClients();
    void refuse(UniqueFd fd, bool forDescriptors);
    void handleClient(StreamClient& client, uint32_t revents);
    void readInput(StreamClient& client);
    void flush(StreamClient& client);
    void setEvents(StreamClient& client, uint32_t events);
    void sweep();
    void cutOff(StreamClient& client, const char* reason);
    void reap();
    void checkDemand();
    void sortServeOrder();
    uint64_t now() const;

    sd_event* event_;
    StreamOptions options_;
    std::string path_;
    bool ownsPath_ = false;
    UniqueFd listenFd_;
    SdEventSourcePtr listenSource_;
    SdEventSourcePtr sweepSource_;
    SdEventSourcePtr holdSource_;
    uint64_t holdArmedUs_ = 0; // 0: off
    bool listenPaused_ = false;
    StreamInfo info_;
    std::vector<std::unique_ptr<StreamClient>> clients_;
    // clients_ in the order publish() serves them: the shortest latency
    // first (accept order among equals), so that a control loop's send()
    // does not wait behind 63 batching clients' queues.  Rebuilt when a
    // client comes, goes or changes its watch.
    std::vector<StreamClient*> serveOrder_;
    bool serveOrderDirty_ = true;
    stream::EncodedBatch batch_;
    StreamStats stats_;
    uint64_t nextClientId_ = 1;
    uint64_t refusedInARow_ = 0;
    uint64_t fdLimit_ = 0; // the soft RLIMIT_NOFILE, after raising it
    std::array<char, kReadChunk> readBuffer_{};
    std::function<void()> demandListener_;
    bool demandDirty_ = true;
    bool notifying_ = false;
    size_t lastClients_ = 0;
    double lastLatencyMs_ = 0;
};

StreamServer::Private::~Private() {
    // Every source is disabled as it is released: none fires into a
    // half-destroyed server.
    clients_.clear();
    sweepSource_.reset();
    holdSource_.reset();
    listenSource_.reset();
    if (ownsPath_)
        unlink(path_.c_str());
}

Result<void> StreamServer::Private::start() {
    if (options_.listenFd >= 0) {
        auto fd = stream::adoptListenSocket(options_.listenFd);
        if (!fd)
            return std::unexpected(fd.error());
        listenFd_ = std::move(*fd);
        path_ = stream::boundPath(listenFd_.get());
    } else {
        auto fd = stream::createListenSocket(options_.path, options_.mode, options_.group);
        if (!fd)
            return std::unexpected(fd.error());
        listenFd_ = std::move(*fd);
        path_ = options_.path;
        ownsPath_ = true;
    }

    // What max-clients needs, within the hard limit; say so when it is not
    // there, rather than failing on the first client too many.
    const uint64_t needed =
        uint64_t(options_.maxClients) + stream::kFdBaseline + options_.fdReserve;
    fdLimit_ = stream::raiseFdSoftLimit(needed);
    if (fdLimit_ < needed)
        log::warning("The descriptor limit {} leaves room for about {} of max-clients {} readings "
                     "clients; raise LimitNOFILE= to {}",
                     fdLimit_,
                     fdLimit_ > stream::kFdBaseline + options_.fdReserve
                         ? fdLimit_ - stream::kFdBaseline - options_.fdReserve
                         : 0,
                     options_.maxClients, needed);

    sd_event_source* listen = nullptr;
    int r = sd_event_add_io(event_, &listen, listenFd_.get(), EPOLLIN, onListenReady, this);
    if (r < 0)
        return fail(r, fmt::format("Failed to watch socket {}: {}", path_, std::strerror(-r)));
    listenSource_.reset(listen);
    const uint64_t interval = sweepIntervalUs(options_.stallTimeoutUs);
    sd_event_source* sweep = nullptr;
    r = sd_event_add_time_relative(event_, &sweep, CLOCK_MONOTONIC, interval, interval / 10,
                                   onSweep, this);
    if (r < 0)
        return fail(r, fmt::format("Failed to add the client sweep timer: {}", std::strerror(-r)));
    sweepSource_.reset(sweep);
    // Off until a client holds readings (publish()).
    sd_event_source* hold = nullptr;
    r = sd_event_add_time(event_, &hold, CLOCK_MONOTONIC, 0, 1000, onHoldExpired, this);
    if (r < 0)
        return fail(r, fmt::format("Failed to add the batching timer: {}", std::strerror(-r)));
    holdSource_.reset(hold);
    sd_event_source_set_enabled(hold, SD_EVENT_OFF);
    sd_event_source_set_description(hold, "stream-hold");
    sd_event_source_set_description(listenSource_.get(), "stream-listen");
    sd_event_source_set_description(sweepSource_.get(), "stream-sweep");
    // Only while there is something to sweep: no wake-up without clients.
    sd_event_source_set_enabled(sweep, SD_EVENT_OFF);
    log::info("Serving readings on {}{}", path_, ownsPath_ ? "" : " (inherited socket)");
    return {};
}

uint64_t StreamServer::Private::now() const {
    uint64_t usec = 0;
    // The loop's cached time: no system call per client.
    sd_event_now(event_, CLOCK_MONOTONIC, &usec);
    return usec;
}

// The callbacks return 0 even when the body failed: a negative return would
// make sd-event disable the source, and the socket would stop serving.
int StreamServer::Private::onListenReady(sd_event_source*, int, uint32_t, void* userdata) noexcept {
    (void)guardCallback("a readings connection", [&] {
        auto* self = static_cast<Private*>(userdata);
        self->acceptClients();
        self->demandDirty_ = true;
        self->checkDemand();
        return 0;
    });
    return 0;
}

void StreamServer::Private::acceptClients() {
    // Counted once per wake-up (a directory read), then kept up to date;
    // the limit read again too, as prlimit(1) may change it at any time.
    size_t openFds = stream::openFdCount();
    fdLimit_ = stream::fdSoftLimit();
    const uint64_t fdLimit = fdLimit_;
    for (int i = 0; i < kAcceptsPerWakeup; ++i) {
        UniqueFd fd(accept4(listenFd_.get(), nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC));
        if (fd) {
            // The kernel hands out the lowest free number, so every one
            // below it is in use: a floor where /proc cannot be read.
            openFds = std::max(openFds + 1, size_t(fd.get()) + 1);
        } else {
            if (errno == EAGAIN || errno == EINTR || errno == ECONNABORTED)
                return;
            // Out of fds: the listening socket stays readable, so pause it
            // until the sweep instead of spinning.
            log::warning("Failed to accept a readings client: {}; pausing", std::strerror(errno));
            sd_event_source_set_enabled(listenSource_.get(), SD_EVENT_OFF);
            listenPaused_ = true;
            armSweep();
            return;
        }
        if (clients_.size() >= options_.maxClients) {
            refuse(std::move(fd), false);
            --openFds;
            continue;
        }
        // Never into the reserve: with it the daemon can still notify
        // systemd, write its store and reload.
        if (openFds + options_.fdReserve > fdLimit) {
            refuse(std::move(fd), true);
            --openFds;
            continue;
        }

        auto client = std::make_unique<StreamClient>(
            stream::SessionLimits{options_.queueLimitBytes, options_.maxLineBytes}, info_);
        client->server = this;
        client->id = nextClientId_++;
        client->fd = std::move(fd);
        sd_event_source* io = nullptr;
        int r =
            sd_event_add_io(event_, &io, client->fd.get(), EPOLLIN, onClientReady, client.get());
        if (r < 0) {
            log::warning("Failed to watch readings client: {}", std::strerror(-r));
            continue;
        }
        client->source.reset(io);
        ucred cred{};
        socklen_t length = sizeof(cred);
        if (getsockopt(client->fd.get(), SOL_SOCKET, SO_PEERCRED, &cred, &length) == 0)
            log::debug("Readings client {} connected: pid {} uid {} gid {}", client->id, cred.pid,
                       cred.uid, cred.gid);
        ++stats_.accepted;
        refusedInARow_ = 0;
        StreamClient& ref = *client;
        clients_.push_back(std::move(client));
        serveOrderDirty_ = true;
        armSweep();
        flush(ref); // HELLO
        if (ref.closeReason)
            reap();
    }
}

void StreamServer::Private::refuse(UniqueFd fd, bool forDescriptors) {
    ++stats_.refused;
    // Once per burst: a client retrying in a loop must not flood the journal.
    if (refusedInARow_++ == 0) {
        if (forDescriptors)
            log::warning("Refusing readings clients: {} connected and the descriptor limit {} "
                         "is reached ({} kept for the daemon)",
                         clients_.size(), fdLimit_, options_.fdReserve);
        else
            log::notice("Refusing readings clients: the limit of {} is reached",
                        options_.maxClients);
    }
    const std::string message =
        forDescriptors
            ? fmt::format("Too many clients ({} connected, out of descriptors), try later",
                          clients_.size())
            : fmt::format("Too many clients (limit {}), try later", options_.maxClients);
    std::string line;
    stream::appendControl(line, stream::WireFormat::Json,
                          stream::errorJson("too-many-clients", message));
    // Best effort: a fresh socket always has room for one line.
    (void)send(fd.get(), line.data(), line.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
}

int StreamServer::Private::onClientReady(sd_event_source*, int, uint32_t revents,
                                         void* userdata) noexcept {
    auto* client = static_cast<StreamClient*>(userdata);
    Private* self = client->server;
    const int r = guardCallback("a readings client", [&] {
        self->handleClient(*client, revents);
        return 0;
    });
    if (r < 0)
        client->closeReason = "internal error";
    // `client` may be freed here; nothing touches it afterwards.
    self->reap();
    return 0;
}

void StreamServer::Private::handleClient(StreamClient& client, uint32_t revents) {
    if (revents & EPOLLIN)
        readInput(client);
    if (client.closeReason)
        return;
    if (revents & (EPOLLHUP | EPOLLERR)) {
        client.closeReason = "hung up";
        return;
    }
    flush(client);
}

void StreamServer::Private::readInput(StreamClient& client) {
    for (int i = 0; i < kReadsPerWakeup; ++i) {
        const ssize_t n = recv(client.fd.get(), readBuffer_.data(), readBuffer_.size(), 0);
        if (n > 0) {
            demandDirty_ = true; // a watch command may change the latency
            serveOrderDirty_ = true;
            client.session.receive(std::string_view(readBuffer_.data(), size_t(n)), info_);
            if (client.session.overflowed()) {
                cutOff(client, "its replies overflowed (it does not read)");
                return;
            }
            continue;
        }
        if (n == 0) {
            // Half-closed: it may still read what we send (socat -u style).
            client.inputClosed = true;
            setEvents(client, client.events & ~uint32_t(EPOLLIN));
            return;
        }
        if (errno == EINTR)
            continue;
        if (errno != EAGAIN)
            client.closeReason = "read error";
        return;
    }
}

void StreamServer::Private::flush(StreamClient& client) {
    client.heldSamples = 0;
    client.holdDeadlineUs = 0;
    if (client.idle) {
        client.idle = false;
        client.progressUs = now();
    }
    while (client.session.pendingBytes() > 0) {
        const std::string_view data = client.session.pending();
        const ssize_t n =
            send(client.fd.get(), data.data(), data.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
        if (n > 0) {
            client.session.consume(size_t(n));
            client.progressUs = now();
            continue;
        }
        if (n < 0 && errno == EINTR)
            continue;
        if (n < 0 && errno == EAGAIN)
            break;
        client.closeReason = "disconnected";
        return;
    }
    const bool waiting = client.session.pendingBytes() > 0;
    client.idle = !waiting;
    const uint32_t events =
        (client.inputClosed ? 0u : uint32_t(EPOLLIN)) | (waiting ? uint32_t(EPOLLOUT) : 0u);
    setEvents(client, events);
}

void StreamServer::Private::setEvents(StreamClient& client, uint32_t events) {
    if (events == client.events)
        return;
    const int r = sd_event_source_set_io_events(client.source.get(), events);
    if (r < 0) {
        log::warning("Failed to update readings client {}: {}", client.id, std::strerror(-r));
        client.closeReason = "internal error";
        return;
    }
    client.events = events;
}

int StreamServer::Private::onSweep(sd_event_source*, uint64_t, void* userdata) noexcept {
    auto* self = static_cast<Private*>(userdata);
    (void)guardCallback("the readings client sweep", [&] {
        self->sweep();
        return 0;
    });
    self->armSweep();
    return 0;
}

void StreamServer::Private::armSweep() {
    if (clients_.empty() && !listenPaused_)
        return; // off (a oneshot that fired, or never armed)
    int enabled = SD_EVENT_OFF;
    sd_event_source_get_enabled(sweepSource_.get(), &enabled);
    if (enabled != SD_EVENT_OFF)
        return;
    sd_event_source_set_time_relative(sweepSource_.get(), sweepIntervalUs(options_.stallTimeoutUs));
    sd_event_source_set_enabled(sweepSource_.get(), SD_EVENT_ONESHOT);
}

void StreamServer::Private::sweep() {
    const uint64_t current = now();
    for (auto& client : clients_) {
        if (client->idle || client->closeReason)
            continue;
        if (current - client->progressUs >= options_.stallTimeoutUs) {
            cutOff(*client, "stalled (it stopped reading)");
        }
    }
    reap();
    if (listenPaused_) {
        listenPaused_ = false;
        sd_event_source_set_enabled(listenSource_.get(), SD_EVENT_ON);
    }
}

void StreamServer::Private::cutOff(StreamClient& client, const char* reason) {
    client.closeReason = reason;
    client.cutOff = true;
    ++stats_.cutOff;
}

void StreamServer::Private::reap() {
    auto dead = std::stable_partition(clients_.begin(), clients_.end(),
                                      [](const auto& client) { return !client->closeReason; });
    for (auto it = dead; it != clients_.end(); ++it) {
        StreamClient& client = **it;
        log::debug("Readings client {} closed: {}; {} readings dropped", client.id,
                   client.closeReason, client.session.droppedTotal());
        if (client.cutOff)
            log::notice("Disconnected readings client {}: {}", client.id, client.closeReason);
        client.source.reset();
    }
    if (dead != clients_.end()) {
        demandDirty_ = true;
        serveOrderDirty_ = true;
    }
    clients_.erase(dead, clients_.end());
    checkDemand();
}

double StreamServer::Private::refillLatencyMs() const {
    double shortest = 0;
    for (const auto& client : clients_)
        if (!client->closeReason && client->session.watching() &&
            (shortest == 0 || client->session.view().latencyMs < shortest))
            shortest = client->session.view().latencyMs;
    if (shortest > 0)
        return shortest;
    return stream::latencyFor(info_.rateHz, info_.defaultLatencyMs, 0).ms;
}

void StreamServer::Private::checkDemand() {
    // The listener may reconfigure the sensor, which may come back here
    // (a failure changes the state): the outer call sees the flag again.
    if (!demandDirty_ || notifying_ || !demandListener_)
        return;
    demandDirty_ = false;
    const size_t clients = clients_.size();
    const double latency = refillLatencyMs();
    if (clients == lastClients_ && latency == lastLatencyMs_)
        return;
    lastClients_ = clients;
    lastLatencyMs_ = latency;
    notifying_ = true;
    demandListener_();
    notifying_ = false;
}

void StreamServer::Private::setInfo(const StreamInfo& info) {
    const StreamInfo before = std::exchange(info_, info);
    demandDirty_ = true;
    serveOrderDirty_ = true; // a rate change changes every grant
    for (auto& client : clients_) {
        client->session.infoChanged(before, info_);
        flush(*client);
    }
    reap();
}

void StreamServer::Private::publish(std::span<const Reading> readings) {
    if (readings.empty())
        return;
    stats_.published += readings.size();
    batch_.reset(readings);
    if (serveOrderDirty_)
        sortServeOrder();
    for (StreamClient* client : serveOrder_) {
        if (client->closeReason)
            continue;
        const uint64_t droppedBefore = client->session.droppedTotal();
        client->session.offer(batch_);
        stats_.dropped += client->session.droppedTotal() - droppedBefore;
        if (client->session.pendingBytes() == 0)
            continue; // decimated out, or not watching
        // Batching (docs/socket-protocol.md, "Latency"): hold the readings
        // while the next batch, as big as this one, would still come within
        // the client's latency; a client whose socket is full is flushed
        // as before.
        client->heldSamples += readings.size();
        const size_t budget = client->session.latencySamples();
        if (budget > 0 && client->idle && client->heldSamples + readings.size() <= budget) {
            // Should the sensor stop, the readings still go out in time.
            if (client->holdDeadlineUs == 0)
                client->holdDeadlineUs = now() + uint64_t(client->session.view().latencyMs * 1000);
            continue;
        }
        flush(*client);
    }
    batch_.reset({});
    armHoldTimer();
    // The fan-out is over: a demand change may now reconfigure the sensor.
    reap();
}

void StreamServer::Private::sortServeOrder() {
    serveOrder_.clear();
    for (const auto& client : clients_)
        serveOrder_.push_back(client.get());
    // 0 (no batching: one refill each) is the most urgent.
    std::stable_sort(serveOrder_.begin(), serveOrder_.end(),
                     [](const StreamClient* a, const StreamClient* b) {
                         return a->session.latencySamples() < b->session.latencySamples();
                     });
    serveOrderDirty_ = false;
}

void StreamServer::Private::armHoldTimer() {
    uint64_t earliest = 0;
    for (const auto& client : clients_)
        if (client->holdDeadlineUs && (earliest == 0 || client->holdDeadlineUs < earliest))
            earliest = client->holdDeadlineUs;
    // Clients hold in step (they start with the same batch), so the
    // earliest deadline moves once per default latency, not per publish().
    if (earliest == holdArmedUs_)
        return;
    holdArmedUs_ = earliest;
    if (earliest == 0) {
        sd_event_source_set_enabled(holdSource_.get(), SD_EVENT_OFF);
        return;
    }
    sd_event_source_set_time(holdSource_.get(), earliest);
    sd_event_source_set_enabled(holdSource_.get(), SD_EVENT_ONESHOT);
}

int StreamServer::Private::onHoldExpired(sd_event_source*, uint64_t, void* userdata) noexcept {
    auto* self = static_cast<Private*>(userdata);
    (void)guardCallback("the readings batching timer", [&] {
        self->holdArmedUs_ = 0;
        const uint64_t current = self->now();
        for (auto& client : self->clients_)
            if (client->holdDeadlineUs && client->holdDeadlineUs <= current && !client->closeReason)
                self->flush(*client);
        self->armHoldTimer();
        self->reap();
        return 0;
    });
    return 0;
}

StreamServer::StreamServer(std::unique_ptr<Private> d) : d_(std::move(d)) {
}
StreamServer::~StreamServer() = default;

Result<std::unique_ptr<StreamServer>> StreamServer::create(sd_event* event,
                                                           const StreamOptions& options) {
    if (!event)
        return fail(-EINVAL, "Failed to create the readings server: no event loop");
    auto d = std::make_unique<Private>(event, options);
    if (auto started = d->start(); !started)
        return std::unexpected(started.error());
    return std::unique_ptr<StreamServer>(new StreamServer(std::move(d)));
}

void StreamServer::setInfo(const StreamInfo& info) {
    d_->setInfo(info);
}

void StreamServer::setCalibration(bool calibrated, const std::string& calibrationId) {
    StreamInfo info = d_->info();
    info.calibrated = calibrated;
    info.calibrationId = calibrationId;
    d_->setInfo(info);
}

void StreamServer::setDevice(const std::string& device, double rateHz, bool temperature,
                             bool gyro) {
    StreamInfo info = d_->info();
    info.device = device;
    info.rateHz = rateHz;
    info.temperature = temperature;
    info.gyro = gyro;
    d_->setInfo(info);
}

void StreamServer::setState(const std::string& state) {
    StreamInfo info = d_->info();
    info.state = state;
    d_->setInfo(info);
}

void StreamServer::setDefaultLatency(double ms) {
    StreamInfo info = d_->info();
    info.defaultLatencyMs = ms;
    d_->setInfo(info);
}

const StreamInfo& StreamServer::info() const {
    return d_->info();
}

void StreamServer::publish(std::span<const Reading> readings) {
    d_->publish(readings);
}

std::chrono::nanoseconds StreamServer::refillLatency() const {
    return std::chrono::round<std::chrono::nanoseconds>(
        std::chrono::duration<double, std::milli>(d_->refillLatencyMs()));
}

void StreamServer::setDemandListener(std::function<void()> listener) {
    d_->setDemandListener(std::move(listener));
}

size_t StreamServer::clientCount() const {
    return d_->clientCount();
}

StreamStats StreamServer::stats() const {
    return d_->stats();
}

const std::string& StreamServer::path() const {
    return d_->path();
}

} // namespace accel
