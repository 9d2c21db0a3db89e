#include "unshake/calib/basin_refinement.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <vector>

#include "unshake/calib/nelder_mead.h"
#include "unshake/util/errors.h"

namespace unshake {

void BasinRefinementOptions::Validate() const {
  Require(evaluations_per_start >= 1, "the refinement's evaluations_per_start must be at least 1");
  Require(second_simplex_scale > 0 && second_simplex_scale <= 1,
          "the refinement's second_simplex_scale must be in (0, 1]");
}

namespace {

// x = [offset change (ms)][, bias change (0.01 rad/s) ×3][, readout change (ms)]: units in which
// the first simplex steps are about 1.
MotionParameters Unpack(const std::vector<double>& x, const SearchSpace& space,
                        const RefinementStart& start) {
  MotionParameters p = space.given;
  p.gyro_bias_rad_s = start.bias_centre_rad_s;
  std::size_t k = 0;
  p.time_offset_ns = start.offset_ns;
  if (space.fit_offset) p.time_offset_ns = start.offset_ns + std::llround(x[k++] * 1e6);
  if (start.free_bias) {
    for (int a = 0; a < 3; ++a) p.gyro_bias_rad_s[a] = start.bias_centre_rad_s[a] + x[k++] * 0.01;
  }
  if (space.fit_readout) p.readout_ns = space.given.readout_ns + std::llround(x[k++] * 1e6);
  return p;
}

std::vector<double> SimplexSteps(const SearchSpace& space, const RefinementStart& start) {
  std::vector<double> steps;
  if (space.fit_offset) steps.push_back(std::max(1.0, space.step_ns * 1e-6));
  if (start.free_bias)
    for (int a = 0; a < 3; ++a) steps.push_back(1.0);
  if (space.fit_readout) steps.push_back(std::max(1.0, 0.2 * space.readout_reach_ms));
  return steps;
}

}  // namespace

RefinedBasin RefineBasin(const CountedObjective& fine, const SearchSpace& space,
                         const RefinementStart& start, int64_t separation_ns,
                         const BasinRefinementOptions& options) {
  auto in_bounds = [&](const MotionParameters& p) {
    if (space.fit_offset && std::llabs(p.time_offset_ns - start.offset_ns) > separation_ns)
      return false;
    return space.BiasWithinBound(p) && space.OffsetWithinRange(p) && space.ReadoutWithinReach(p);
  };
  auto f = [&](const std::vector<double>& x) {
    const MotionParameters p = Unpack(x, space, start);
    if (!in_bounds(p)) return std::numeric_limits<double>::infinity();
    return fine.Cost(p) + space.BiasPriorCost(p, start.bias_centre_rad_s);
  };
  const std::vector<double> steps = SimplexSteps(space, start), x0(steps.size(), 0.0);
  RefinedBasin out;
  std::vector<double> x = x0;
  if (steps.empty()) {  // nothing free: the bias alone asked, and fixed at the log's
    out.cost = f(x0);
  } else {
    const int budget = options.evaluations_per_start;
    x = NelderMead(f, x0, steps, budget, &out.cost, nullptr);
    // A second, smaller simplex from the result: NM stalls on the small kernel-raster ripples.
    std::vector<double> small = steps;
    for (double& v : small) v *= options.second_simplex_scale;
    x = NelderMead(f, x, small, budget / 2, &out.cost, nullptr);
  }
  out.parameters = Unpack(x, space, start);
  return out;
}

}  // namespace unshake
