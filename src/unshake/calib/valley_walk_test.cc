#include "unshake/calib/valley_walk.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace unshake {
namespace {

// An analytic valley: the bias that fits offset δ (ms from the start) is b0 + slope·δ, and the
// fit cost along it has two basins, the start (δ = 0, deeper) and δ = 6 ms.
const Eigen::Vector3d kB0(0.01, -0.02, 0.005);
const Eigen::Vector3d kSlope(0.004, -0.002, 0.001);  // rad/s per ms

double OffsetMs(const MotionParameters& p) { return p.time_offset_ns * 1e-6; }
Eigen::Vector3d ValleyBias(double offset_ms) { return kB0 + kSlope * offset_ms; }

double Fit(const MotionParameters& p) {
  const double d = OffsetMs(p);
  const double off_valley = (p.gyro_bias_rad_s - ValleyBias(d)).squaredNorm() / (0.002 * 0.002);
  return -1.2 * std::exp(-d * d / 2) - std::exp(-(d - 6) * (d - 6) / 2) + off_valley;
}

MotionParameters Start() {
  MotionParameters p;
  p.gyro_bias_rad_s = kB0;
  return p;
}

ValleyWalkOptions Options() {
  ValleyWalkOptions o;
  o.bias_per_ms = kSlope;
  return o;
}

TEST(ValleyWalk, MovesToTheBasinTheJudgePrefers) {
  // The judge prefers the second basin (the fit's shallower one) and the valley's own bias.
  auto judge = [](const MotionParameters& p) {
    const double d = OffsetMs(p) - 6;
    return 1 + 0.01 * d * d + (p.gyro_bias_rad_s - ValleyBias(OffsetMs(p))).norm();
  };
  const ValleyWalkResult r = WalkOffsetValley(Fit, judge, Start(), Options());
  EXPECT_NEAR(OffsetMs(r.parameters), 6.0, 1e-9);
  EXPECT_LT((r.parameters.gyro_bias_rad_s - ValleyBias(6.0)).cwiseAbs().maxCoeff(), 0.001);
  EXPECT_LT(r.judge_best, r.judge_start);
  EXPECT_EQ(r.profile.size(), 21u);  // ±10 ms in 1 ms steps
  // Only the two basins are judged.
  int judged = 0;
  for (const auto& q : r.profile) judged += std::isfinite(q.judge_cost);
  EXPECT_EQ(judged, 2);
}

TEST(ValleyWalk, StaysWhereTheJudgeAgreesWithTheFitOrBarelyDisagrees) {
  auto prefers_start = [](const MotionParameters& p) {
    return 1 + 0.01 * OffsetMs(p) * OffsetMs(p);
  };
  EXPECT_EQ(WalkOffsetValley(Fit, prefers_start, Start(), Options()).parameters.time_offset_ns, 0);
  // The second basin is better by 0.1%, under the default margin of 0.3%.
  auto barely = [](const MotionParameters& p) {
    return std::fabs(OffsetMs(p) - 6) < 0.5 ? 0.999 : 1.0;
  };
  EXPECT_EQ(WalkOffsetValley(Fit, barely, Start(), Options()).parameters.time_offset_ns, 0);
  ValleyWalkOptions no_margin = Options();
  no_margin.min_judge_gain = 0;
  EXPECT_NEAR(OffsetMs(WalkOffsetValley(Fit, barely, Start(), no_margin).parameters), 6.0, 1e-9);
}

TEST(ValleyWalk, StopsAtTheEndOfTheLog) {
  // Offsets beyond +3 ms are off the log (+infinity): the walk keeps to the rest.
  auto fit = [](const MotionParameters& p) {
    return OffsetMs(p) > 3.5 ? std::numeric_limits<double>::infinity() : Fit(p);
  };
  auto judge = [](const MotionParameters& p) {
    return 1 + 0.01 * (OffsetMs(p) - 6) * (OffsetMs(p) - 6);
  };
  const ValleyWalkResult r = WalkOffsetValley(fit, judge, Start(), Options());
  EXPECT_EQ(r.parameters.time_offset_ns, 0);  // no basin but the start on the reachable side
  for (const auto& q : r.profile) EXPECT_LE(q.time_offset_ns, 3'000'000);
}

TEST(ValleyWalk, RejectsBadOptions) {
  ValleyWalkOptions o;
  o.step_ns = 0;
  EXPECT_THROW(WalkOffsetValley(Fit, Fit, Start(), o), std::invalid_argument);
}

}  // namespace
}  // namespace unshake
