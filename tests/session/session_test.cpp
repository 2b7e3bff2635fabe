// SPDX-License-Identifier: LGPL-2.1-or-later
/*
 * The calibration session without a bus: callers are plain names, the store
 * is a committer that holds each write until the test completes it, and the
 * samples come from the simulated MPU6050 turned through the poses.
 */
#include <random>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "held_committer.h"
#include "session/calibration_record.h"
#include "session/calibration_session.h"
#include "support/simulated_mpu6050.h"

namespace accel {
namespace {

using test::HeldCommitter;
using test::SensorOptions;
using test::SimulatedMpu6050;

struct Events : CalibrationSession::Listener {
    unsigned changes = 0;
    std::vector<unsigned> captured;
    std::vector<std::pair<bool, std::string>> ends;
    void sessionChanged() override { ++changes; }
    void poseCaptured(unsigned pose) override { captured.push_back(pose); }
    void finished(bool ok, const std::string& message) override { ends.emplace_back(ok, message); }
};

class SessionTest : public testing::Test {
protected:
    SessionTest() : sensor_(SensorOptions{.seed = 33}), session_(committer_, SessionDefaults{}) {
        session_.setListener(&events_);
        session_.setDevice(device());
    }

    SessionDevice device(double scale = 0) const {
        return SessionDevice{"mpu6050", scale > 0 ? scale : sensor_.options().scale, 100};
    }

    StartRequest request() const {
        StartRequest r;
        r.secondsPerPose = 2;
        r.gravity.value = sensor_.options().gravity;
        return r;
    }

    // A person turning the board through every pose (auto capture).
    void playAllPoses() {
        for (const PoseSpec& spec : poseDesign(session_.wizard().poseCount())) {
            std::vector<Sample> moving = sensor_.pose(spec.direction, 0.6);
            std::normal_distribution<double> wobble(0, 2500);
            for (Sample& s : moving)
                for (int a = 0; a < 3; ++a)
                    s.counts[a] = static_cast<int16_t>(
                        std::clamp(s.counts[a] + wobble(rng_), -32000.0, 32000.0));
            session_.feed(moving);
            session_.feed(sensor_.pose(spec.direction, 4));
        }
    }

    // Started by "alice", every pose captured, fitted.
    void reachReview() {
        ASSERT_TRUE(session_.start("alice", request()));
        playAllPoses();
        ASSERT_EQ(session_.wizard().state(), WizardState::Review);
        Result<std::string> report = session_.fit("alice");
        ASSERT_TRUE(report) << report.error().message;
    }

    SimulatedMpu6050 sensor_;
    HeldCommitter committer_;
    Events events_;
    CalibrationSession session_;
    std::mt19937_64 rng_{7};
};

TEST_F(SessionTest, AFullRunIsStoredAndEndsTheSession) {
    ASSERT_TRUE(session_.start("alice", request()));
    EXPECT_EQ(session_.owner(), "alice");
    playAllPoses();
    EXPECT_EQ(events_.captured.size(), 9u);
    Result<std::string> report = session_.fit("alice");
    ASSERT_TRUE(report) << report.error().message;
    // The fit's figures leave the session once, as the report document.
    const nlohmann::json json = nlohmann::json::parse(*report);
    EXPECT_EQ(json["status"], "ok");
    EXPECT_EQ(json["poses"].size(), 9u);
    EXPECT_TRUE(json.contains("residual_rms"));

    bool saved = false;
    ASSERT_TRUE(session_.save("alice", [&](Result<void> r) { saved = r.has_value(); }));
    ASSERT_EQ(committer_.records.size(), 1u);
    const CalibrationRecord& record = committer_.records[0];
    EXPECT_EQ(record.device, "mpu6050");
    EXPECT_EQ(record.method, "gauss-newton/9");
    EXPECT_EQ(record.scale, sensor_.options().scale);
    EXPECT_EQ(record.gravity, sensor_.options().gravity);
    EXPECT_FALSE(record.id.empty());
    EXPECT_EQ(record.metrics.count("residual_rms"), 1u);
    EXPECT_EQ(record.metrics.count("loo_rms"), 0u); // nine poses: no accuracy invented
    EXPECT_TRUE(session_.saving());
    EXPECT_FALSE(saved);

    committer_.complete({});
    EXPECT_TRUE(saved);
    EXPECT_FALSE(session_.saving());
    EXPECT_EQ(session_.wizard().state(), WizardState::Idle);
    EXPECT_EQ(session_.owner(), "");
}

TEST_F(SessionTest, OthersAreBusyAndNoSessionIsInvalidState) {
    EXPECT_EQ(session_.capture("alice", 1).error().kind, ErrorKind::InvalidState);
    EXPECT_EQ(session_.cancel("alice").error().kind, ErrorKind::InvalidState);
    ASSERT_TRUE(session_.start("alice", request()));
    EXPECT_EQ(session_.checkStart("bob").error().kind, ErrorKind::Busy);
    EXPECT_EQ(session_.start("bob", request()).error().kind, ErrorKind::Busy);
    EXPECT_EQ(session_.capture("bob", 1).error().kind, ErrorKind::Busy);
    EXPECT_EQ(session_.extend("bob", 12).error().kind, ErrorKind::Busy);
    EXPECT_EQ(session_.fit("bob").error().kind, ErrorKind::Busy);
    EXPECT_EQ(session_.cancel("bob").error().kind, ErrorKind::Busy);
    EXPECT_EQ(session_.exportCapture("bob").error().kind, ErrorKind::Busy);
    EXPECT_EQ(session_.owner(), "alice");
    // Not yet captured anything, not yet in review.
    EXPECT_EQ(session_.exportCapture("alice").error().kind, ErrorKind::InvalidState);
    EXPECT_EQ(session_.fit("alice").error().kind, ErrorKind::InvalidState);
    EXPECT_EQ(session_.capture("alice", 10).error().kind, ErrorKind::InvalidArgs);
    EXPECT_EQ(session_.extend("alice", 12).error().kind, ErrorKind::InvalidState);
    // The owner may restart.
    EXPECT_TRUE(session_.start("alice", request()));
    EXPECT_TRUE(session_.cancel("alice"));
    EXPECT_EQ(session_.owner(), "");
    EXPECT_TRUE(session_.start("bob", request()));
}

TEST_F(SessionTest, WhileSavingStartFitAndCancelAreBusy) {
    reachReview();
    ASSERT_TRUE(session_.save("alice", [](Result<void>) {}));
    EXPECT_EQ(session_.start("alice", request()).error().kind, ErrorKind::Busy);
    EXPECT_EQ(session_.start("bob", request()).error().kind, ErrorKind::Busy);
    EXPECT_EQ(session_.fit("alice").error().kind, ErrorKind::Busy);
    EXPECT_EQ(session_.extend("alice", 12).error().kind, ErrorKind::Busy);
    EXPECT_EQ(session_.cancel("alice").error().kind, ErrorKind::Busy);
    EXPECT_EQ(session_.save("alice", [](Result<void>) {}).error().kind, ErrorKind::Busy);
    EXPECT_EQ(committer_.records.size(), 1u);
    committer_.complete({});
    EXPECT_TRUE(session_.start("bob", request()));
}

TEST_F(SessionTest, ASaveWhoseOwnerLeftTouchesNoOtherSession) {
    reachReview();
    bool saved = false;
    ASSERT_TRUE(session_.save("alice", [&](Result<void> r) { saved = r.has_value(); }));
    session_.callerLeft("alice");
    EXPECT_EQ(session_.owner(), "");
    EXPECT_EQ(session_.wizard().state(), WizardState::Idle);
    EXPECT_TRUE(session_.saving());
    // Nobody's session can begin before the write is done...
    EXPECT_EQ(session_.start("bob", request()).error().kind, ErrorKind::Busy);
    committer_.complete({});
    EXPECT_TRUE(saved); // the calibration asked for is stored all the same
    EXPECT_FALSE(session_.saving());
    // ...and then it is bob's, untouched by the earlier completion.
    ASSERT_TRUE(session_.start("bob", request()));
    EXPECT_EQ(session_.owner(), "bob");
    EXPECT_EQ(session_.wizard().state(), WizardState::Waiting);
}

TEST_F(SessionTest, AFailedStoreKeepsTheSessionInReview) {
    reachReview();
    Result<void> outcome;
    ASSERT_TRUE(session_.save("alice", [&](Result<void> r) { outcome = std::move(r); }));
    committer_.complete(fail(-EROFS, "Failed to write: read-only file system"));
    ASSERT_FALSE(outcome);
    EXPECT_EQ(outcome.error().kind, ErrorKind::StoreFailed);
    EXPECT_NE(outcome.error().message.find("read-only"), std::string::npos);
    EXPECT_EQ(session_.owner(), "alice");
    EXPECT_EQ(session_.wizard().state(), WizardState::Review);
    // Retried, or exported.
    EXPECT_TRUE(session_.exportCapture("alice"));
    EXPECT_TRUE(session_.save("alice", [](Result<void>) {}));
    EXPECT_EQ(committer_.records.size(), 2u);
    EXPECT_NE(committer_.records[0].id, committer_.records[1].id);
}

TEST_F(SessionTest, NeedsAStreamingDeviceAndEndsWhenItsScaleChanges) {
    session_.setDevice(std::nullopt);
    EXPECT_EQ(session_.start("alice", request()).error().kind, ErrorKind::NoDevice);
    session_.setDevice(device());
    ASSERT_TRUE(session_.start("alice", request()));
    // Lost and back at the same range: the session goes on.
    session_.setDevice(std::nullopt);
    session_.setDevice(device());
    EXPECT_EQ(session_.owner(), "alice");
    session_.setDevice(device(sensor_.options().scale * 2));
    EXPECT_EQ(session_.owner(), "");
    EXPECT_EQ(session_.wizard().state(), WizardState::Idle);
    ASSERT_FALSE(events_.ends.empty());
    EXPECT_FALSE(events_.ends.back().first);
}

TEST_F(SessionTest, ACallerLeavingEndsOnlyItsOwnSession) {
    ASSERT_TRUE(session_.start("alice", request()));
    session_.callerLeft("bob");
    EXPECT_EQ(session_.owner(), "alice");
    session_.callerLeft("alice");
    EXPECT_EQ(session_.owner(), "");
}

TEST_F(SessionTest, ExportsTheCaptureDocument) {
    ASSERT_TRUE(session_.start("alice", request()));
    playAllPoses();
    Result<std::string> document = session_.exportCapture("alice");
    ASSERT_TRUE(document) << document.error().message;
    const nlohmann::json json = nlohmann::json::parse(*document);
    EXPECT_EQ(json["format"], "accelcal-capture/1");
    EXPECT_EQ(json["poses"].size(), 9u);
}

TEST_F(SessionTest, DescribesTheDefaultDesignWhenIdle) {
    Result<PoseSpec> first = session_.describePose(1);
    ASSERT_TRUE(first);
    EXPECT_EQ(first->label, poseDesign(9)[0].label);
    EXPECT_EQ(session_.describePose(10).error().kind, ErrorKind::InvalidArgs);
    StartRequest twelve = request();
    twelve.poses = 12;
    ASSERT_TRUE(session_.start("alice", twelve));
    EXPECT_TRUE(session_.describePose(12));
    EXPECT_EQ(session_.describePose(13).error().kind, ErrorKind::InvalidArgs);
}

TEST(StartRequest, GravityComesWholeFromTheRequestOrTheDefaults) {
    const SessionDefaults defaults{GravitySetting{.latitudeDeg = 48.1, .altitudeM = 500}};
    const SessionDevice device{"mpu6050", 0.0006, 50};
    WizardOptions fromDefaults = resolveStartRequest(StartRequest{}, defaults, device);
    EXPECT_EQ(fromDefaults.gravity, defaults.gravity);
    EXPECT_EQ(fromDefaults.scale, 0.0006);
    EXPECT_EQ(fromDefaults.rateHz, 50);
    EXPECT_EQ(fromDefaults.device, "mpu6050");

    StartRequest withG;
    withG.gravity.value = 9.81;
    WizardOptions fromRequest = resolveStartRequest(withG, defaults, device);
    // Not mixed with the configured latitude.
    EXPECT_EQ(fromRequest.gravity, GravitySetting{.value = 9.81});
}

TEST(CalibrationRecord, CarriesTheFitAndItsMetrics) {
    CalibrationReport report;
    report.fit.model.S = Mat3::Identity() * 1.01;
    report.fit.model.O = Vec3(0.1, -0.2, 0.3);
    report.fit.residualRms = 0.002;
    report.fit.iterations = 4;
    report.fit.leaveOneOutRms = 0.004;
    report.designConditioning = 3.5;
    report.scale = 0.0006;
    report.gravity = 9.81;
    report.poses.resize(12);
    const CalibrationRecord record = makeCalibrationRecord(report, "mpu6050", 1234, "id-1");
    EXPECT_EQ(record.model.S, report.fit.model.S);
    EXPECT_EQ(record.model.O, report.fit.model.O);
    EXPECT_EQ(record.method, "gauss-newton/12");
    EXPECT_EQ(record.createdAtUs, 1234);
    EXPECT_EQ(record.id, "id-1");
    EXPECT_EQ(record.metrics.at("residual_rms"), 0.002);
    EXPECT_EQ(record.metrics.at("iterations"), 4);
    EXPECT_EQ(record.metrics.at("conditioning"), 3.5);
    EXPECT_EQ(record.metrics.at("loo_rms"), 0.004);
    EXPECT_EQ(record.metrics.count("loo_max"), 0u);
    EXPECT_FALSE(record.temperatureC); // a device without a temperature channel
    report.temperatureC = 31.5;
    EXPECT_EQ(makeCalibrationRecord(report, "mpu6050", 1234, "id-1").temperatureC, 31.5);
}

} // namespace
} // namespace accel
