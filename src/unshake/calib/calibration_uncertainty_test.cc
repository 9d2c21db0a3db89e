// The uncertainty and the apply rule on fixed inputs (calib/calibration_uncertainty.h): patches
// whose costs are parabolas around their own minima give the half-width the header derives, a
// flat cost gives no bound and keeps the given values.
#include "unshake/calib/calibration_uncertainty.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace unshake {
namespace {

// Patch i costs a·(x − mᵢ)², the minimum at the mean of the mᵢ (0 here).
std::vector<double> ParabolaCosts(const std::vector<double>& minima, double a, double x) {
  std::vector<double> c;
  for (double m : minima) c.push_back(a * (x - m) * (x - m));
  return c;
}

double SampleSd(const std::vector<double>& v) {
  double mean = 0, ss = 0;
  for (double x : v) mean += x / v.size();
  for (double x : v) ss += (x - mean) * (x - mean);
  return std::sqrt(ss / (v.size() - 1));
}

TEST(CalibrationUncertainty, CostExcessStatisticIsThePairedT) {
  // Excesses 1, 2, 3: mean 2, sd 1, n 3 -> 2 / (1 / sqrt 3).
  EXPECT_NEAR(CostExcessStatistic({1, 2, 3}, {0, 0, 0}), 2 * std::sqrt(3.0), 1e-12);
  EXPECT_EQ(CostExcessStatistic({5, 5}, {5, 5}), 0.0);  // no excess
  EXPECT_EQ(CostExcessStatistic({1, 1}, {0, 0}), std::numeric_limits<double>::infinity());
  EXPECT_EQ(CostExcessStatistic({0, -1}, {0, 0}), 0.0);  // better than the minimum
  EXPECT_EQ(CostExcessStatistic({std::nan(""), 1}, {0, 0}),
            std::numeric_limits<double>::infinity());
}

// A parabolic cost of known width: the statistic is |x|·√n/(2·sd(mᵢ)), so the half-width is
// 2·z·sd(mᵢ)/√n on either side, whatever the curvature and the steps.
TEST(CalibrationUncertainty, ParabolicPatchesGiveTheKnownHalfWidth) {
  const std::vector<double> minima = {-3, -1, -0.5, 0, 0.5, 1, 3, 0};
  const double expected_z1 = 2 * SampleSd(minima) / std::sqrt(minima.size());
  for (double a : {0.01, 1.0, 40.0}) {
    for (double z : {1.0, 2.0}) {
      for (double sign : {-1.0, 1.0}) {
        const ProfileSide side =
            ProfileHalfWidth([&](double d) { return ParabolaCosts(minima, a, sign * d); },
                             ParabolaCosts(minima, a, 0), 0.1, 1.5, 100, z);
        EXPECT_TRUE(side.bounded);
        EXPECT_NEAR(side.half_width, z * expected_z1, 1e-9) << a << " " << z;
        EXPECT_LE(side.evaluations, 12);
      }
    }
  }
}

// A flat cost: nothing tells any point from the minimum, so the profile runs to its limit
// unbounded; and the rule keeps the given values.
TEST(CalibrationUncertainty, FlatCostKeepsTheGivenValues) {
  const std::vector<double> flat(8, 0.25);
  const ProfileSide side = ProfileHalfWidth([&](double) { return flat; }, flat, 0.5, 1.5, 150, 1.0);
  EXPECT_FALSE(side.bounded);
  EXPECT_EQ(side.half_width, 150);

  SearchSpace space;
  space.fit_offset = space.fit_bias = true;
  space.given.time_offset_ns = 20'000'000;
  MotionParameters estimate = space.given;
  estimate.time_offset_ns = 62'000'000;
  estimate.gyro_bias_rad_s = Eigen::Vector3d(0.01, 0, 0);
  CalibrationUncertainty u;
  u.time_offset_ms = u.time_offset_toward_given_ms = side.half_width;
  u.estimate_change_px = u.bias_change_px = 5;  // visible, were it determined
  u.given_excess = u.given_bias_excess = 0;
  const CalibrationUncertaintyOptions options;
  const ParameterDecisions d = DecideParameters(space, estimate, u, options);
  EXPECT_FALSE(d.any_applied());
  EXPECT_NE(d.time_offset.why.find("within the estimate's uncertainty"), std::string::npos)
      << d.time_offset.why;
  EXPECT_NE(d.gyro_bias.why.find("which was kept"), std::string::npos) << d.gyro_bias.why;
  const MotionParameters kept = ApplyDecisions(space, estimate, d);
  EXPECT_EQ(kept.time_offset_ns, space.given.time_offset_ns);
  EXPECT_EQ(kept.gyro_bias_rad_s, space.given.gyro_bias_rad_s);
}

// Each reason of the rule, one at a time.
TEST(CalibrationUncertainty, RuleAppliesOnlyWhatThePhotoDetermines) {
  SearchSpace space;
  space.fit_offset = space.fit_bias = true;
  MotionParameters estimate;
  estimate.time_offset_ns = 40'000'000;
  estimate.gyro_bias_rad_s = Eigen::Vector3d(0, 0.02, 0);
  CalibrationUncertainty determined;
  determined.time_offset_ms = determined.time_offset_toward_given_ms = 2;
  determined.given_excess = determined.given_bias_excess = 30;
  determined.estimate_change_px = 4;
  determined.bias_change_px = 1.5;
  const CalibrationUncertaintyOptions options;
  ParameterDecisions d = DecideParameters(space, estimate, determined, options);
  EXPECT_TRUE(d.time_offset.applied);
  EXPECT_TRUE(d.gyro_bias.applied);
  EXPECT_EQ(ApplyDecisions(space, estimate, d).time_offset_ns, estimate.time_offset_ns);

  CalibrationUncertainty u = determined;
  u.given_excess = 0.5;  // the given values are as good
  EXPECT_FALSE(DecideParameters(space, estimate, u, options).time_offset.applied);
  u = determined;
  u.estimate_change_px = 0.3;  // below what the photo resolves
  d = DecideParameters(space, estimate, u, options);
  EXPECT_FALSE(d.time_offset.applied);
  EXPECT_NE(d.time_offset.why.find("0.30 px"), std::string::npos) << d.time_offset.why;
  u = determined;
  u.given_bias_excess = 0.2;  // the bias follows the offset's decision
  d = DecideParameters(space, estimate, u, options);
  EXPECT_TRUE(d.time_offset.applied);
  EXPECT_TRUE(d.gyro_bias.applied);

  space.fit_offset = false;  // the bias alone: its own test
  d = DecideParameters(space, estimate, u, options);
  EXPECT_FALSE(d.gyro_bias.applied);
  EXPECT_EQ(d.time_offset.why, "not calibrated");
  EXPECT_EQ(ApplyDecisions(space, estimate, d).gyro_bias_rad_s, Eigen::Vector3d::Zero());
  EXPECT_TRUE(DecideParameters(space, estimate, determined, options).gyro_bias.applied);
  space.fit_offset = true;

  space.fit_bias = false;  // what is not calibrated is never applied
  d = DecideParameters(space, estimate, determined, options);
  EXPECT_TRUE(d.time_offset.applied);
  EXPECT_EQ(d.gyro_bias.why, "not calibrated");
}

TEST(CalibrationUncertainty, OptionsAreValidated) {
  CalibrationUncertaintyOptions o;
  EXPECT_NO_THROW(o.Validate());
  o.z = 0;
  EXPECT_THROW(o.Validate(), std::invalid_argument);
  o = {};
  o.growth = 1;
  EXPECT_THROW(o.Validate(), std::invalid_argument);
  o = {};
  o.min_kernel_change_px = -1;
  EXPECT_THROW(o.Validate(), std::invalid_argument);
}

}  // namespace
}  // namespace unshake
