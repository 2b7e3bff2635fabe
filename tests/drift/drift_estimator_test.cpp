// SPDX-License-Identifier: LGPL-2.1-or-later
/*
 * The drift watch and its offset refinement on the simulated MPU6050: a
 * board calibrated with the product's own pipeline, then used (rests in
 * orientations, moved by hand between them), simulated as fast as the
 * machine goes.
 */
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "capture/calibrate.h"
#include "capture/test_poses.h"
#include "drift/drift_estimator.h"
#include "drift/offset_refinement.h"
#include "sensor/correction.h"
#include "support/held_out.h"

namespace accel {
namespace {

using test::kMg;
using test::SensorOptions;
using test::SimulatedMpu6050;

// A board in use: the sensor, the calibration the daemon applies, the watch.
class BoardInUse {
public:
    explicit BoardInUse(const SensorOptions& options, const DriftOptions& drift = {})
        : sensor_(options) {
        CalibrateOptions calibrate_options;
        calibrate_options.gravity.value = options.gravity;
        const auto report = calibrate(test::simulatedCapture(sensor_, 9, 5.0), calibrate_options);
        EXPECT_TRUE(report);
        if (report)
            correction_.model = report->fit.model;
        correction_.scale = options.scale;
        DriftOptions watchOptions = drift;
        watchOptions.gravity = options.gravity;
        watch_ = DriftEstimator(watchOptions);
    }

    // The hand moves the board to `direction`, lets go, and it rests there.
    void rest(const Vec3& direction, double seconds, double moveSeconds = 2.0) {
        feed(sensor_.transition(facing_, direction, moveSeconds));
        feed(sensor_.pose(direction, seconds));
        facing_ = direction.normalized();
    }

    void feed(const std::vector<Sample>& samples) {
        for (const Sample& sample : samples) {
            const auto event = watch_.add(correction_.apply(sample, seq_++));
            if (event == DriftEstimator::Event::Advised) {
                ++advices_;
                advisedAtPeriod_ = watch_.estimate().periodsSeen;
            }
        }
    }

    SimulatedMpu6050& sensor() { return sensor_; }
    DriftEstimator& watch() { return watch_; }
    const Correction& correction() const { return correction_; }
    unsigned advices() const { return advices_; }
    uint64_t advisedAtPeriod() const { return advisedAtPeriod_; }

private:
    SimulatedMpu6050 sensor_;
    Correction correction_;
    DriftEstimator watch_;
    Vec3 facing_ = Vec3::UnitZ();
    uint64_t seq_ = 0;
    unsigned advices_ = 0;
    uint64_t advisedAtPeriod_ = 0;
};

// A sensor with the datasheet's spread, its noise and placement scatter,
// and a tenth of the datasheet's nonlinearity (real parts fit to 0.2 mg).
SensorOptions usualSensor(uint64_t seed) {
    SensorOptions options;
    options.seed = seed;
    options.placementErrorDeg = 1;
    options.nonlinearityFs = 0.0005;
    return options;
}

std::vector<Vec3> sixFaces() {
    return {Vec3::UnitZ(),  -Vec3::UnitY(), Vec3::UnitX(),
            -Vec3::UnitZ(), Vec3::UnitY(),  -Vec3::UnitX()};
}

Vec3 randomUnit(std::mt19937_64& rng) {
    std::normal_distribution<double> normal;
    const double x = normal(rng);
    const double y = normal(rng);
    const double z = normal(rng);
    return Vec3(x, y, z).normalized();
}

TEST(DriftEstimator, NothingIsKnownBeforeARest) {
    BoardInUse board(usualSensor(1));
    EXPECT_FALSE(board.watch().estimate().known());
    EXPECT_TRUE(std::isnan(board.watch().estimate().rmsMg));
    // Shorter than minPeriodSeconds: the hand may not have let go.
    board.rest(Vec3::UnitZ(), 1.5);
    board.rest(Vec3::UnitX(), 1.0);
    EXPECT_FALSE(board.watch().estimate().known());
    board.rest(Vec3::UnitY(), 5);
    board.rest(Vec3::UnitZ(), 1.0); // ends the rest on Y
    const DriftEstimate& estimate = board.watch().estimate();
    ASSERT_TRUE(estimate.known());
    EXPECT_EQ(estimate.orientations, 1u);
    EXPECT_EQ(estimate.stillPeriods, 1u);
    EXPECT_LT(std::abs(estimate.rmsMg), 0.5);
    EXPECT_GT(estimate.sinceNs, 0);
    EXPECT_FALSE(board.watch().advised());
    EXPECT_TRUE(board.watch().reason().empty());
}

TEST(DriftEstimator, ALongRestIsCutIntoPeriodsOfOneOrientation) {
    BoardInUse board(usualSensor(2));
    board.rest(Vec3::UnitZ(), 200);
    // 60 s periods while it rests, without waiting for a move.
    EXPECT_EQ(board.watch().estimate().periodsSeen, 3u);
    board.rest(Vec3(1, 0, 0.05), 5); // the rest of the long one ends here
    board.rest(Vec3(0, 0.1, 1), 5);  // 6 degrees from Z: the same orientation
    board.watch().flush();
    const DriftEstimate& estimate = board.watch().estimate();
    EXPECT_EQ(estimate.periodsSeen, 6u);
    EXPECT_EQ(estimate.orientations, 2u);
    EXPECT_EQ(estimate.stillPeriods, 4u); // the last three rests on Z, one on X
}

TEST(DriftEstimator, ARestNeverSpansAGapInTheStream) {
    BoardInUse board(usualSensor(3));
    auto first = board.sensor().pose(Vec3::UnitZ(), 10);
    auto second = board.sensor().pose(Vec3::UnitZ(), 10);
    for (Sample& sample : second)
        sample.timestampNs += 5'000'000'000; // the buffer was off for 5 s
    board.feed(first);
    board.feed(second);
    board.watch().flush();
    EXPECT_EQ(board.watch().estimate().periodsSeen, 2u);
    // The clock set backwards is a gap too, not a rest of negative length.
    auto third = board.sensor().pose(Vec3::UnitZ(), 10);
    for (Sample& sample : third)
        sample.timestampNs -= 3'600'000'000'000;
    board.feed(third);
    board.watch().flush();
    EXPECT_EQ(board.watch().estimate().periodsSeen, 3u);
}

TEST(DriftEstimator, OrientationsAreBoundedLeastRecentReplaced) {
    BoardInUse board(usualSensor(4));
    std::mt19937_64 rng(4);
    for (int i = 0; i < 120; ++i)
        board.rest(randomUnit(rng), 3, 1);
    board.watch().flush();
    const DriftEstimate& estimate = board.watch().estimate();
    EXPECT_EQ(estimate.periodsSeen, 120u);
    EXPECT_EQ(estimate.orientations, DriftEstimator::kClusters);
    EXPECT_LT(estimate.rmsMg, 0.6);
    // The oldest orientations went: the estimate rests on recent rests only.
    EXPECT_LT(estimate.stillPeriods, 120u);
}

TEST(DriftEstimator, AOneOffRestIsForgotten) {
    BoardInUse board(usualSensor(5));
    const std::vector<Vec3> faces = {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()};
    for (int cycle = 0; cycle < 2; ++cycle)
        for (const Vec3& face : faces)
            board.rest(face, 5);
    // One rest reads 8 mg high on Z (a lift in an elevator, a knock) ...
    board.sensor().setOffsetDrift(Vec3(0, 0, 8 * kMg));
    board.rest(Vec3::UnitZ(), 5);
    board.sensor().setOffsetDrift(Vec3::Zero());
    // ... and the next rest there reads as before.
    board.rest(Vec3::UnitX(), 5);
    board.rest(Vec3::UnitZ(), 5);
    board.rest(Vec3::UnitY(), 5);
    board.watch().flush();
    EXPECT_EQ(board.advices(), 0u);
    EXPECT_LT(board.watch().estimate().rmsMg, 0.6);
}

/*
 * The figure: a 3 mg offset change (any direction) is reported within 10
 * still periods when the board rests in 3 or more orientations that span
 * the sphere (faces, or the corners of a tetrahedron: over those
 * |a| - g has an RMS of 3 / sqrt(3) = 1.73 mg, above the default 1 mg).
 * Each orientation must show the change twice (one odd rest is not a
 * drift), so the periods needed are about twice the orientations.
 */
struct ChangeCase {
    const char* name;
    std::vector<Vec3> orientations;
};

uint64_t periodsToReport(const std::vector<Vec3>& orientations, uint64_t seed) {
    BoardInUse board(usualSensor(seed));
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> seconds(3, 30);
    for (int cycle = 0; cycle < 2; ++cycle)
        for (const Vec3& orientation : orientations)
            board.rest(orientation, seconds(rng));
    EXPECT_EQ(board.advices(), 0u);
    EXPECT_LT(board.watch().estimate().rmsMg, 0.8);
    const uint64_t before = board.watch().estimate().periodsSeen;

    board.sensor().setOffsetDrift(randomUnit(rng) * 3 * kMg);
    for (int cycle = 0; cycle < 6 && board.advices() == 0; ++cycle)
        for (const Vec3& orientation : orientations)
            board.rest(orientation, seconds(rng));
    if (board.advices() == 0)
        return 1000;
    EXPECT_EQ(board.advices(), 1u);
    return board.advisedAtPeriod() - before;
}

TEST(DriftEstimator, ThreeMgOffsetChangeIsReportedWithinTenStillPeriods) {
    const double t = 1 / std::sqrt(3.0);
    const std::vector<ChangeCase> cases = {
        {"three faces", {Vec3::UnitX(), -Vec3::UnitY(), Vec3::UnitZ()}},
        {"tetrahedron", {Vec3(t, t, t), Vec3(t, -t, -t), Vec3(-t, t, -t), Vec3(-t, -t, t)}},
        {"five faces",
         {Vec3::UnitZ(), Vec3::UnitX(), -Vec3::UnitZ(), Vec3::UnitY(), -Vec3::UnitX()}},
        {"six faces", sixFaces()},
    };
    for (const ChangeCase& c : cases) {
        uint64_t worst = 0;
        for (uint64_t seed = 1; seed <= 12; ++seed) {
            const uint64_t periods = periodsToReport(c.orientations, seed);
            worst = std::max(worst, periods);
            EXPECT_LE(periods, 10u) << c.name << " seed " << seed;
        }
        RecordProperty(fmt::format("periods_to_report_{}", c.orientations.size()),
                       std::to_string(worst));
    }
}

/*
 * 24 simulated hours of a stable sensor in normal use: mostly on its desk
 * (+Z), picked up now and then and put down anywhere, rests from seconds
 * to twenty minutes.  No advice, ever.
 */
TEST(DriftEstimator, StableSensorInNormalUseIsNeverAdvisedIn24Hours) {
    for (uint64_t seed : {11u, 12u}) {
        BoardInUse board(usualSensor(seed));
        std::mt19937_64 rng(seed);
        std::uniform_real_distribution<double> unit(0, 1);
        double simulated = 0, worst = 0;
        while (simulated < 24 * 3600) {
            const Vec3 where = unit(rng) < 0.5 ? Vec3::UnitZ() : randomUnit(rng);
            const double seconds = 3 * std::pow(400.0, unit(rng)); // 3 s .. 20 min
            const double move = 1 + 3 * unit(rng);
            board.rest(where, seconds, move);
            simulated += seconds + move;
            if (board.watch().estimate().orientations >= 3)
                worst = std::max(worst, board.watch().estimate().rmsMg);
        }
        board.watch().flush();
        EXPECT_EQ(board.advices(), 0u) << "seed " << seed;
        EXPECT_FALSE(board.watch().advised());
        EXPECT_LT(worst, 1.0) << "seed " << seed;
        EXPECT_GE(board.watch().estimate().orientations, 3u);
        RecordProperty(fmt::format("worst_estimate_mg_{}", seed), std::to_string(worst));
        RecordProperty(fmt::format("rests_{}", seed),
                       std::to_string(board.watch().estimate().periodsSeen));
    }
}

TEST(DriftEstimator, AdviceIsGivenOnceAndResetForgetsTheOldCalibration) {
    BoardInUse board(usualSensor(6));
    board.sensor().setOffsetDrift(Vec3(2, -2, 2) * kMg);
    const std::vector<Vec3> faces = {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()};
    for (int cycle = 0; cycle < 5; ++cycle)
        for (const Vec3& face : faces)
            board.rest(face, 5);
    EXPECT_EQ(board.advices(), 1u);
    EXPECT_TRUE(board.watch().advised());
    const std::string reason = board.watch().reason();
    EXPECT_NE(reason.find("3 orientations"), std::string::npos) << reason;
    EXPECT_NE(reason.find("bound of 1.00 mg"), std::string::npos) << reason;

    board.watch().reset();
    EXPECT_FALSE(board.watch().advised());
    EXPECT_FALSE(board.watch().estimate().known());
    for (int cycle = 0; cycle < 3; ++cycle)
        for (const Vec3& face : faces)
            board.rest(face, 5);
    EXPECT_EQ(board.advices(), 2u); // the new calibration is judged afresh
}

TEST(DriftEstimator, TheBoundAndTheEvidenceAreSettings) {
    DriftOptions options;
    options.boundMg = 3.0;
    options.minOrientations = 4;
    BoardInUse board(usualSensor(7), options);
    board.sensor().setOffsetDrift(Vec3(2, -2, 2) * kMg); // 2 mg per face
    const std::vector<Vec3> faces = {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()};
    for (int cycle = 0; cycle < 4; ++cycle)
        for (const Vec3& face : faces)
            board.rest(face, 5);
    EXPECT_EQ(board.advices(), 0u);
    EXPECT_NEAR(board.watch().estimate().rmsMg, 2.0, 0.4);
}

/*
 * Offset refinement, the figure: a stale offset of 3 mg (any direction)
 * back to <= 1 mg RMS at 200 held-out orientations, S untouched, from two
 * rests on each face of the board.
 */
TEST(OffsetRefinement, StaleOffsetOf3MgComesBackBelow1MgHeldOut) {
    const std::vector<Vec3> faces = {Vec3::UnitZ(),  -Vec3::UnitY(), Vec3::UnitX(),
                                     -Vec3::UnitZ(), Vec3::UnitY(),  -Vec3::UnitX()};
    std::vector<double> fresh, stale, refined;
    for (uint64_t seed = 1; seed <= 8; ++seed) {
        BoardInUse board(usualSensor(seed));
        const CalibrationModel model = board.correction().model;
        const auto heldOut = test::randomOrientations(200, 100 + seed);
        fresh.push_back(test::heldOutError(model, board.sensor(), heldOut).rmsMg);
        std::mt19937_64 rng(seed);
        board.sensor().setOffsetDrift(randomUnit(rng) * 3 * kMg);
        stale.push_back(test::heldOutError(model, board.sensor(), heldOut).rmsMg);
        for (int cycle = 0; cycle < 2; ++cycle)
            for (const Vec3& face : faces)
                board.rest(face, 5);
        board.watch().flush();

        RefinementOptions options;
        options.gravity = board.sensor().options().gravity;
        const auto refinement = refineOffset(model, board.watch().clusters(), options);
        ASSERT_TRUE(refinement) << "seed " << seed << ": " << refinement.error();
        EXPECT_EQ(refinement->orientations, 6u);
        EXPECT_LT(refinement->heldOutMg, 0.5 * refinement->beforeMg);
        CalibrationModel next = model;
        next.O = refinement->offset;
        refined.push_back(test::heldOutError(next, board.sensor(), heldOut).rmsMg);
        EXPECT_LE(refined.back(), 1.0) << "seed " << seed;
        EXPECT_GT(stale.back(), 1.2) << "seed " << seed;
        // The offset moved by the drift, within a fraction of it.
        const Vec3 moved = (refinement->offset - model.O) - board.sensor().offsetDrift();
        EXPECT_LT(moved.norm(), 0.5 * kMg) << "seed " << seed;
    }
    RecordProperty("fresh_median_mg", std::to_string(test::median(fresh)));
    RecordProperty("stale_median_mg", std::to_string(test::median(stale)));
    RecordProperty("refined_median_mg", std::to_string(test::median(refined)));
    RecordProperty("refined_worst_mg",
                   std::to_string(*std::max_element(refined.begin(), refined.end())));
}

TEST(OffsetRefinement, RefusedWithoutOrientationsThatSpanTheSphere) {
    BoardInUse board(usualSensor(21));
    board.sensor().setOffsetDrift(Vec3(2, -2, 2) * kMg);
    RefinementOptions options;
    options.gravity = board.sensor().options().gravity;
    // Three faces: three unknowns, nothing left to judge the refit on.
    for (int cycle = 0; cycle < 2; ++cycle)
        for (const Vec3& face : std::vector<Vec3>{Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()})
            board.rest(face, 5);
    board.watch().flush();
    auto refused = refineOffset(board.correction().model, board.watch().clusters(), options);
    ASSERT_FALSE(refused);
    EXPECT_NE(refused.error().find("3 orientations"), std::string::npos) << refused.error();

    // Six orientations, all turned about the y axis: O's y does not show.
    board.watch().reset();
    for (int cycle = 0; cycle < 2; ++cycle)
        for (int k = 0; k < 6; ++k) {
            const double angle = k * std::numbers::pi / 3;
            board.rest(Vec3(std::cos(angle), 0, std::sin(angle)), 5);
        }
    board.watch().flush();
    ASSERT_GE(board.watch().estimate().orientations, 6u);
    refused = refineOffset(board.correction().model, board.watch().clusters(), options);
    ASSERT_FALSE(refused);
    EXPECT_NE(refused.error().find("do not span"), std::string::npos) << refused.error();
}

TEST(OffsetRefinement, RefusedWhenTheCalibrationStillHolds) {
    BoardInUse board(usualSensor(22));
    for (int cycle = 0; cycle < 2; ++cycle)
        for (const Vec3& face : sixFaces())
            board.rest(face, 5);
    board.watch().flush();
    RefinementOptions options;
    options.gravity = board.sensor().options().gravity;
    const auto refused = refineOffset(board.correction().model, board.watch().clusters(), options);
    ASSERT_FALSE(refused);
    EXPECT_NE(refused.error().find("no clear gain"), std::string::npos) << refused.error();
}

} // namespace
} // namespace accel
