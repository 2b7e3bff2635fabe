// SPDX-License-Identifier: LGPL-2.1-or-later
// The Allan deviation and the figures read off it, on noise whose figures
// are known in closed form (IEEE Std 952-1997, annex C).
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "fit/allan.h"

namespace accel::fit {
namespace {

constexpr double kRateHz = 100;

std::vector<double> whiteNoise(size_t n, double sigma, std::mt19937& rng) {
    std::normal_distribution<double> noise(0, sigma);
    std::vector<double> x(n);
    for (double& v : x)
        v = noise(rng);
    return x;
}

TEST(Allan, WhiteNoiseFallsAsTheRootOfTauWithItsCoefficient) {
    std::mt19937 rng(952);
    const double sigma = 0.01; // per sample: N = sigma / sqrt(rate)
    const std::vector<double> x = whiteNoise(200'000, sigma, rng);
    const auto curve = allanDeviation(x, kRateHz);
    ASSERT_GT(curve.size(), 30u);
    EXPECT_DOUBLE_EQ(curve.front().tau, 1 / kRateHz);
    for (const AllanPoint& p : curve) {
        if (p.tau > 10) // beyond, too few clusters for a few per cent
            continue;
        EXPECT_NEAR(p.sigma * std::sqrt(p.tau), sigma / std::sqrt(kRateHz),
                    0.08 * sigma / std::sqrt(kRateHz))
            << "tau " << p.tau;
    }

    auto figures = noiseFigures(x, kRateHz);
    ASSERT_TRUE(figures) << figures.error().message;
    EXPECT_NEAR(figures->whiteNoise, sigma / std::sqrt(kRateHz), 0.05 * sigma / std::sqrt(kRateHz));
    // Pure white noise has no floor within the recording.
    EXPECT_GT(figures->biasInstabilityTau, 100.0);
}

TEST(Allan, AWanderingBiasMakesTheFloorWhereTheoryPutsIt) {
    // White noise N plus a rate random walk K: sigma^2 = N^2 / tau + K^2 tau / 3,
    // lowest at tau = sqrt(3) N / K, where sigma^2 = 2 N K / sqrt(3).
    std::mt19937 rng(1997);
    const double n = 0.002, k = 2e-5;
    std::vector<double> x = whiteNoise(400'000, n * std::sqrt(kRateHz), rng);
    std::normal_distribution<double> step(0, k / std::sqrt(kRateHz));
    double bias = 0;
    for (double& v : x) {
        bias += step(rng);
        v += bias;
    }
    auto figures = noiseFigures(x, kRateHz);
    ASSERT_TRUE(figures) << figures.error().message;
    const double tauFloor = std::sqrt(3.0) * n / k;
    const double sigmaFloor = std::sqrt(2 * n * k / std::sqrt(3.0));
    EXPECT_NEAR(figures->whiteNoise, n, 0.1 * n);
    EXPECT_GT(figures->biasInstabilityTau, tauFloor / 3);
    EXPECT_LT(figures->biasInstabilityTau, tauFloor * 3);
    EXPECT_NEAR(figures->biasInstability * 0.664, sigmaFloor, 0.25 * sigmaFloor);
    EXPECT_FALSE(figures->floorAtLongestTau);
}

TEST(Allan, TooLittleOrBadDataIsRefused) {
    std::mt19937 rng(1);
    EXPECT_FALSE(noiseFigures(whiteNoise(50, 1, rng), kRateHz));
    std::vector<double> x = whiteNoise(1000, 1, rng);
    EXPECT_FALSE(noiseFigures(x, 0));
    x[500] = std::nan("");
    auto bad = noiseFigures(x, kRateHz);
    ASSERT_FALSE(bad);
    EXPECT_EQ(bad.error().kind, ErrorKind::InvalidArgs);
}

} // namespace
} // namespace accel::fit
