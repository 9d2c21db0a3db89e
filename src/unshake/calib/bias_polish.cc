#include "unshake/calib/bias_polish.h"

#include <cmath>
#include <limits>
#include <vector>

#include "unshake/calib/nelder_mead.h"
#include "unshake/util/errors.h"

namespace unshake {

void BiasPolishOptions::Validate() const {
  Require(evaluations >= 0, "polish_evaluations must not be negative");
  Require(bias_prior >= 0 && std::isfinite(bias_prior), "polish_bias_prior must not be negative");
  Require(patches >= 0, "polish_patches must not be negative");
  Require(step_rad_s > 0 && std::isfinite(step_rad_s), "polish_step_rad_s must be positive");
}

MotionParameters PolishBias(const CountedObjective& polish, const CountedObjective& autocorrelation,
                            const SearchSpace& space, const Eigen::Vector3d& bias_centre_rad_s,
                            const MotionParameters& from, const BiasPolishOptions& options) {
  auto unpack = [&](const std::vector<double>& x) {
    MotionParameters p = from;
    for (int a = 0; a < 3; ++a) p.gyro_bias_rad_s[a] = from.gyro_bias_rad_s[a] + x[a];
    return p;
  };
  auto g = [&](const std::vector<double>& x) {
    const MotionParameters p = unpack(x);
    if (!space.BiasWithinBound(p)) return std::numeric_limits<double>::infinity();
    const double drift = space.DriftPx(p.gyro_bias_rad_s - bias_centre_rad_s);
    return polish.Cost(p) + options.bias_prior * drift * drift;
  };
  double value = 0;
  const std::vector<double> zero(3, 0.0), steps(3, options.step_rad_s);
  const double start_value = g(zero);
  const MotionParameters polished =
      unpack(NelderMead(g, zero, steps, options.evaluations, &value, nullptr));
  if (std::isfinite(value) && value < start_value &&
      (!options.gate || autocorrelation.Cost(polished) < autocorrelation.Cost(from)))
    return polished;
  return from;
}

}  // namespace unshake
