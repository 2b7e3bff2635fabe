// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "base/result.h"
#include "fit/model.h"

/*
 * The gyroscope's scale and misalignment from the moves between still poses
 * (issue 24, item 4): the method of Tedaldi, Pretto and Menegatti, "A robust
 * and easy to implement method for IMU calibration without external
 * equipments" (ICRA 2014), which imu_tk implements offline.
 *
 * The calibrated accelerometer is the reference.  At rest before a move it
 * measures gravity's direction g0 in its own frame, at rest after it g1.
 * Integrating the corrected angular rate over the move gives the rotation R
 * of the board between the two rests (the body frame at the start to the
 * body frame at the end), and a right gyro turns one into the other:
 *
 *     g1 = R^T g0,   R = prod_j exp([w_j dt_j]x),   w = T K (v - b),
 *
 * with v the gyro's reading (rad/s), b its bias (from the rests, not fitted
 * here), K = diag(kx, ky, kz) its scale factors and T its misalignment into
 * the accelerometer's frame (ones on the diagonal, six small terms off it:
 * imu_tk's convention, so that its published figures compare directly).
 * The nine parameters minimise sum |R^T g0 - g1|^2 over the moves.
 *
 * What the moves cannot say: a rotation about gravity leaves g unchanged,
 * so a run that only ever turns the board about the vertical determines
 * nothing, and a run without rotation about an axis cannot fit that axis's
 * scale.  Each parameter's standard error comes with the fit, and one above
 * the limits of GyroFitOptions leaves the fit undetermined, with the
 * parameters named.
 */
namespace accel::fit {

struct GyroModel {
    Mat3 misalignment = Mat3::Identity(); // T: unit diagonal
    Vec3 scale = Vec3::Ones();            // K: the diagonal
    Vec3 bias = Vec3::Zero();             // b, rad/s

    Vec3 correct(const Vec3& rate) const {
        return misalignment * scale.asDiagonal() * (rate - bias);
    }
};

/*
 * One move: the gyro's readings (rad/s, as read, bias included) from the
 * end of one rest to the start of the next, with the time each covers, and
 * gravity's direction at the two rests in the calibrated accelerometer's
 * frame (any length; only the direction is used).
 */
struct GyroMove {
    std::vector<Vec3> rates;
    std::vector<double> dt; // s, one per rate: the time to the next reading
    Vec3 gravityBefore = Vec3::UnitZ();
    Vec3 gravityAfter = Vec3::UnitZ();
};

// The rotation (start body frame to end body frame) that `model` integrates
// over `move`: midpoint rule between consecutive readings.
Mat3 integrateMove(const GyroModel& model, const GyroMove& move);

// The angle (degrees) between where `model` turns gravity and where the
// accelerometer found it after the move.
double moveErrorDegrees(const GyroModel& model, const GyroMove& move);

// The total rotation about each axis of the accelerometer's frame over the
// moves, degrees (sum of |w_i| dt): what there is to fit each scale from.
Vec3 rotationPerAxisDegrees(std::span<const GyroMove> moves);

/*
 * What a chip's T and K can be: the datasheet (PS-MPU-6000A, 6.1) gives the
 * sensitivity's tolerance as +-3 % and the cross-axis sensitivity as +-2 %;
 * a scale beyond 1 +- 10 % or a misalignment term beyond 0.1 (5.7 degrees)
 * is three times that and more: a fit that wandered along a direction the
 * moves do not see (K's z going to 0 while T's z column grows to match it,
 * when the board never turns about z), or a broken file.  The
 * accelerometer's plausibility limits (fit/plausibility.h) are the same.
 */
inline constexpr double kMaxGyroScaleError = 0.1;
inline constexpr double kMaxGyroMisalignment = 0.1;

struct GyroFitOptions {
    // A parameter whose standard error is above these is not determined by
    // the moves.  0.5 % of scale is what a hand-turned run reaches on each
    // axis it turns about (the t265 recording: 0.05 %); 0.3 degrees of
    // misalignment, 5 mrad, is the datasheet's cross-axis sensitivity (+-2 %)
    // resolved well enough to be worth applying.
    double maxScaleStderr = 0.005;
    double maxMisalignmentStderr = 0.005;
    // Fewer moves than this cannot hold nine parameters with any redundancy
    // (each gives two independent equations).
    size_t minMoves = 6;
    int maxIterations = 200;
};

struct GyroFit {
    GyroModel model;
    Vec3 scaleStderr = Vec3::Zero();
    // T(0,1) T(0,2) T(1,0) T(1,2) T(2,0) T(2,1), as in the parameter vector.
    std::array<double, 6> misalignmentStderr{};
    bool determined = false;
    // When not determined: what the moves lack, in words ("the scale of z
    // (+-1.3 %): the moves turn the board about z by 12 degrees in all").
    std::vector<std::string> undetermined;
    // The axes the moves do not turn the board about enough: their scale,
    // or a misalignment term that multiplies their rate, is undetermined.
    std::array<bool, 3> axisUndetermined{};
    size_t moves = 0;
    Vec3 rotationDegrees = Vec3::Zero();   // rotationPerAxisDegrees() of the moves
    double rmsErrorDegrees = 0;            // over the moves fitted, after the fit
    double rmsErrorUncorrectedDegrees = 0; // the same with T = I, K = 1 (bias removed)
    int iterations = 0;
    bool converged = false;
};

/*
 * Fits T and K with `bias` held, by the accelerometer's Gauss-Newton with
 * Levenberg-Marquardt damping (minimise() in levenberg_marquardt.h, its stop
 * rule at 1e-9) from T = I, K = 1, the Jacobian by central differences.  Fails on fewer than
 * options.minMoves moves or a non-finite reading; an undetermined fit is a result, not an error.
 */
Result<GyroFit> fitGyro(std::span<const GyroMove> moves, const Vec3& bias,
                        const GyroFitOptions& options = {});

/*
 * How the fit does on moves it did not see: the moves are dealt into folds
 * (move k into fold k % folds), each fold measured by a fit of the others.
 * The RMS of moveErrorDegrees() over all moves, each measured by a fit that
 * did not use it, and the same without correction.
 */
struct GyroHeldOut {
    double rmsErrorDegrees = 0;
    double rmsErrorUncorrectedDegrees = 0;
    size_t moves = 0;
    size_t folds = 0; // 2: halves; moves: leave-one-move-out
};
// Two folds, alternate moves: a recording's dozens of moves.
Result<GyroHeldOut> gyroHeldOut(std::span<const GyroMove> moves, const Vec3& bias,
                                const GyroFitOptions& options = {});
// One fold per move: the nine-pose run's eight moves, whose halves (four)
// are too few to fit nine parameters (options.minMoves).
Result<GyroHeldOut> gyroLeaveOneMoveOut(std::span<const GyroMove> moves, const Vec3& bias,
                                        const GyroFitOptions& options = {});

/*
 * Whether T and K are worth applying, the one decision for a recording
 * (calib-wizard fit --gyro) and the live nine-pose run: the fit converged,
 * is determined, and on moves it did not use it turns gravity closer to
 * where the accelerometer found it than the gyro does uncorrected.  The
 * text says so, or why not, and, when the moves lack rotation about an
 * axis, what the person could do; `between` names what the moves join
 * ("rests", "poses").  `heldOut` is nullopt when the moves were too few to
 * test (fewer than `movesToTest`).
 */
struct GyroVerdict {
    bool applies = false;
    std::string text; // "applies: ..." or "not applied: ..."
};
GyroVerdict judgeGyroFit(const GyroFit& fit, const std::optional<GyroHeldOut>& heldOut,
                         size_t movesToTest, std::string_view between);

} // namespace accel::fit
