// SPDX-License-Identifier: LGPL-2.1-or-later
#include "wizard/gyro_moves.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

namespace accel {

namespace {

std::string poseName(unsigned pose, const std::string& label) {
    return fmt::format("pose {} ({})", pose, label);
}

constexpr double kGyroMoveNsPerSecond = 1e9;

} // namespace

void GyroMoveRecorder::start(double rateHz, const GyroMoveLimits& limits) {
    clear();
    limits_ = limits;
    groupSize_ = rateHz > kFitRateHz && std::isfinite(rateHz)
                     ? static_cast<unsigned>(std::ceil(rateHz / kFitRateHz))
                     : 1;
}

void GyroMoveRecorder::clear() {
    const GyroMoveLimits limits = limits_;
    const unsigned groupSize = groupSize_;
    *this = GyroMoveRecorder();
    limits_ = limits;
    groupSize_ = groupSize;
}

void GyroMoveRecorder::add(int64_t rawNs, int64_t timeNs,
                           const std::optional<std::array<int16_t, 3>>& gyro) {
    if (lastRawNs_) {
        const int64_t step = rawNs - *lastRawNs_;
        if (step <= 0 || (typicalStepNs_ > 0 && double(step) > kHoleSteps * typicalStepNs_))
            groupFlags_ |= kHoleBefore;
        else
            typicalStepNs_ = typicalStepNs_ > 0 ? typicalStepNs_ + (double(step) - typicalStepNs_) /
                                                                       kStepFollowSamples
                                                : double(step);
    }
    lastRawNs_ = rawNs;
    if (!gyro) {
        // A sample without the gyro is a hole in its integral.
        groupFlags_ |= kHoleBefore;
    } else {
        for (size_t a = 0; a < 3; ++a) {
            const int16_t v = (*gyro)[a];
            groupSum_[a] += v;
            if (v == std::numeric_limits<int16_t>::max() ||
                v == std::numeric_limits<int16_t>::min())
                groupFlags_ |= kSaturated;
        }
        groupTimeSum_ += timeNs;
        if (++groupCount_ >= groupSize_)
            flushGroup();
    }
    trim(timeNs);
}

void GyroMoveRecorder::flushGroup() {
    if (groupCount_ == 0)
        return;
    Entry entry;
    entry.timeNs = groupTimeSum_ / int64_t(groupCount_);
    for (size_t a = 0; a < 3; ++a)
        entry.counts[a] = float(groupSum_[a] / groupCount_);
    entry.flags = groupFlags_;
    buffer_.push_back(entry);
    groupSum_ = {};
    groupTimeSum_ = 0;
    groupCount_ = 0;
    groupFlags_ = 0;
}

void GyroMoveRecorder::trim(int64_t nowNs) {
    if (open_ && !open_->tooLong &&
        double(nowNs - open_->fromNs) > limits_.maxSeconds * kGyroMoveNsPerSecond)
        open_->tooLong = true; // said when the next pose ends it
    if (open_ && !open_->tooLong)
        return;
    while (!buffer_.empty() && buffer_.front().timeNs < nowNs - kLeadNs)
        buffer_.pop_front();
}

std::optional<std::string> GyroMoveRecorder::closeMove(const OpenMove& open, int64_t toNs,
                                                       RecordedGyroMove& move) const {
    if (open.tooLong)
        return fmt::format("it took more than {:.0f} s, more than is kept of a move",
                           limits_.maxSeconds);
    std::vector<const Entry*> entries;
    for (const Entry& entry : buffer_)
        if (entry.timeNs >= open.fromNs && entry.timeNs <= toNs)
            entries.push_back(&entry);
    if (entries.size() < 2)
        return std::string("the gyro has no readings of it");
    for (size_t j = 0; j < entries.size(); ++j) {
        // The first entry's hole lies before the move began.
        if (j > 0 && (entries[j]->flags & kHoleBefore))
            return std::string("the gyro's samples have a hole in it (lost samples, a sample "
                               "without the gyro, or a clock step), so its integral would be "
                               "wrong");
        if (entries[j]->flags & kSaturated)
            return std::string("the gyro was at the end of its range during it (turned faster "
                               "than it measures); turn the board more slowly");
    }
    for (size_t j = 0; j < entries.size(); ++j) {
        const Entry& e = *entries[j];
        move.rates.emplace_back(e.counts[0], e.counts[1], e.counts[2]);
        // The time to the next entry; the last one takes its predecessor's.
        const size_t k = std::min(j, entries.size() - 2);
        move.dt.push_back(double(entries[k + 1]->timeNs - entries[k]->timeNs) /
                          kGyroMoveNsPerSecond);
    }
    return std::nullopt;
}

void GyroMoveRecorder::poseCaptured(unsigned pose, const std::string& label,
                                    const Vec3& accelMeanCounts, int64_t firstNs, int64_t lastNs) {
    flushGroup();
    // Into the still window by the edge, never past its middle.
    const int64_t edgeNs = std::min(
        static_cast<int64_t>(limits_.edgeSeconds * kGyroMoveNsPerSecond), (lastNs - firstNs) / 2);
    firstNs += edgeNs;
    lastNs -= edgeNs;
    if (open_) {
        RecordedGyroMove move;
        move.fromPose = open_->pose;
        move.fromLabel = open_->label;
        move.toPose = pose;
        move.toLabel = label;
        move.accelBefore = open_->accel;
        move.accelAfter = accelMeanCounts;
        if (std::optional<std::string> why = closeMove(*open_, firstNs, move))
            dropped_.push_back(
                {open_->pose, pose,
                 fmt::format("the move from {} to {} is not used: {}",
                             poseName(open_->pose, open_->label), poseName(pose, label), *why)});
        else
            moves_.push_back(std::move(move));
    }
    open_ = OpenMove{pose, label, accelMeanCounts, lastNs, false};
    while (!buffer_.empty() && buffer_.front().timeNs < lastNs)
        buffer_.pop_front();
}

} // namespace accel
