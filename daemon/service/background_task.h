// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <functional>
#include <optional>
#include <thread>

#include <systemd/sd-event.h>

#include "base/result.h"
#include "base/sd_ptr.h"
#include "base/unique_fd.h"

namespace accel {

/*
 * One piece of blocking work (a file write with its fsyncs) off the event
 * loop, so that the bus and the socket stay responsive on slow storage.
 * The work runs on a thread with nothing shared but its own captures; its
 * result comes back to the loop through an eventfd, and `done` runs there.
 * One task at a time.
 */
class BackgroundTask {
public:
    using Work = std::function<Result<void>()>;
    using Done = std::function<void(Result<void>)>;

    explicit BackgroundTask(sd_event* event);
    // Waits for a running task (its `done` is not called).
    ~BackgroundTask();
    BackgroundTask(const BackgroundTask&) = delete;
    BackgroundTask& operator=(const BackgroundTask&) = delete;

    // ErrorKind::Busy while a task runs.
    Result<void> run(Work work, Done done);
    bool running() const { return thread_.joinable(); }
    // Waits for a running task and drops its `done` uncalled.
    void abandon();

private:
    static int onFinished(sd_event_source* s, int fd, uint32_t revents, void* userdata) noexcept;

    sd_event* event_;
    UniqueFd eventFd_;
    SdEventSourcePtr source_;
    std::thread thread_;
    std::optional<Result<void>> result_; // written by the thread before it signals
    Done done_;
};

} // namespace accel
