// SPDX-License-Identifier: LGPL-2.1-or-later
#include "service/background_task.h"

#include <cerrno>
#include <cstring>
#include <exception>

#include <fmt/core.h>
#include <sys/epoll.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include "base/guard_callback.h"
#include "base/log.h"

namespace accel {

BackgroundTask::BackgroundTask(sd_event* event) : event_(event) {
}

BackgroundTask::~BackgroundTask() {
    abandon();
}

void BackgroundTask::abandon() {
    if (thread_.joinable())
        thread_.join();
    done_ = nullptr;
}

Result<void> BackgroundTask::run(Work work, Done done) {
    if (thread_.joinable())
        return fail(ErrorKind::Busy, "Failed to start: a write is already in progress");
    if (!eventFd_) {
        eventFd_.reset(::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK));
        if (!eventFd_)
            return fail(-errno, fmt::format("Failed to create an eventfd: {}", strerror(errno)));
        sd_event_source* source = nullptr;
        int r = sd_event_add_io(event_, &source, eventFd_.get(), EPOLLIN,
                                &BackgroundTask::onFinished, this);
        if (r < 0)
            return fail(r, fmt::format("Failed to watch the eventfd: {}", strerror(-r)));
        source_.reset(source);
    }
    result_.reset();
    done_ = std::move(done);
    const int fd = eventFd_.get();
    // The thread touches only `work`, `result_` and the eventfd; the loop
    // reads `result_` after the eventfd says it is written (write/read of
    // the eventfd order the two).
    thread_ = std::thread([this, fd, work = std::move(work)]() noexcept {
        try {
            result_ = work();
        } catch (const std::exception& e) {
            result_ = fail(-EIO, std::string("Failed: unexpected exception: ") + e.what());
        } catch (...) {
            result_ = fail(-EIO, "Failed: unexpected exception");
        }
        const uint64_t one = 1;
        while (::write(fd, &one, sizeof(one)) < 0 && errno == EINTR) {
        }
    });
    return {};
}

int BackgroundTask::onFinished(sd_event_source*, int fd, uint32_t, void* userdata) noexcept {
    auto* self = static_cast<BackgroundTask*>(userdata);
    return guardCallback("background task", [&] {
        uint64_t count = 0;
        if (::read(fd, &count, sizeof(count)) < 0 || !self->thread_.joinable())
            return 0; // spurious wake-up, or the task was abandoned
        self->thread_.join();
        Result<void> result = self->result_.value_or(fail(-EIO, "Failed: no result"));
        Done done = std::move(self->done_);
        self->done_ = nullptr;
        if (done)
            done(std::move(result));
        return 0;
    });
}

} // namespace accel
