#include "unshake/calib/valley_walk.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "unshake/calib/nelder_mead.h"
#include "unshake/util/errors.h"

namespace unshake {

void ValleyWalkOptions::Validate() const {
  Require(reach_ns >= 0, "valley walk: reach_ns must be >= 0");
  Require(step_ns > 0, "valley walk: step_ns must be > 0");
  Require(bias_evaluations >= 0, "valley walk: bias_evaluations must be >= 0");
  Require(bias_step_rad_s > 0, "valley walk: bias_step_rad_s must be > 0");
  Require(basin_steps >= 1, "valley walk: basin_steps must be >= 1");
  Require(min_judge_gain >= 0 && min_judge_gain < 1,
          "valley walk: min_judge_gain must be in [0, 1)");
  Require(bias_per_ms.allFinite(), "valley walk: bias_per_ms must be finite");
}

ValleyWalkResult WalkOffsetValley(const std::function<double(const MotionParameters&)>& fit_cost,
                                  const std::function<double(const MotionParameters&)>& judge_cost,
                                  const MotionParameters& start, const ValleyWalkOptions& options) {
  options.Validate();
  ValleyWalkResult result;
  result.parameters = start;
  result.judge_start = result.judge_best = judge_cost(start);
  ++result.evaluations;
  result.profile.push_back(
      {start.time_offset_ns, start.gyro_bias_rad_s, fit_cost(start), result.judge_start});
  ++result.evaluations;
  const double reach_ms = options.reach_ns / 1e6, step_ms = options.step_ns / 1e6;
  const int steps = static_cast<int>(std::floor(reach_ms / step_ms + 1e-9));
  // Outward from the start in each direction, each point from its neighbour's bias: the valley
  // bends, and a fresh fit from the start's bias would fall out of it.
  for (int direction : {-1, 1}) {
    MotionParameters previous = start;
    for (int k = 1; k <= steps; ++k) {
      const double offset_ms = direction * k * step_ms;
      MotionParameters p = previous;
      p.time_offset_ns = start.time_offset_ns + std::llround(offset_ms * 1e6);
      p.gyro_bias_rad_s += options.bias_per_ms * (direction * step_ms);
      auto f = [&](const std::vector<double>& x) {
        MotionParameters q = p;
        for (int a = 0; a < 3; ++a) q.gyro_bias_rad_s[a] += x[a];
        return fit_cost(q);
      };
      double value = 0;
      const std::vector<double> x =
          NelderMead(f, {0, 0, 0}, std::vector<double>(3, options.bias_step_rad_s),
                     options.bias_evaluations, &value, &result.evaluations);
      if (!std::isfinite(value)) break;  // off the log
      for (int a = 0; a < 3; ++a) p.gyro_bias_rad_s[a] += x[a];
      result.profile.push_back({p.time_offset_ns, p.gyro_bias_rad_s, value, 0.0});
      previous = p;
    }
  }
  // The fit's basins along the valley: points lowest within ± basin_steps (the re-fits are noisy,
  // so adjacent points alone would make spurious basins). The judge chooses among them.
  std::sort(result.profile.begin(), result.profile.end(),
            [](const auto& a, const auto& b) { return a.time_offset_ns < b.time_offset_ns; });
  const int n = static_cast<int>(result.profile.size());
  for (int i = 0; i < n; ++i) {
    auto& point = result.profile[i];
    if (point.time_offset_ns == start.time_offset_ns) continue;  // judged above
    bool basin = i > 0 && i + 1 < n;  // the ends are cut off by the reach, not minima
    for (int j = std::max(0, i - options.basin_steps);
         basin && j <= std::min(n - 1, i + options.basin_steps); ++j) {
      if (j != i && result.profile[j].fit_cost <= point.fit_cost) basin = false;
    }
    if (!basin) {
      point.judge_cost = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    MotionParameters p = start;
    p.time_offset_ns = point.time_offset_ns;
    p.gyro_bias_rad_s = point.bias;
    point.judge_cost = judge_cost(p);
    ++result.evaluations;
    if (point.judge_cost < result.judge_best &&
        point.judge_cost < result.judge_start * (1 - options.min_judge_gain)) {
      result.judge_best = point.judge_cost;
      result.parameters = p;
    }
  }
  return result;
}

void CalibrationValleyOptions::Validate() const {
  Require(judge_patches >= 1, "valley_judge_patches must be at least 1");
  walk.Validate();
}

namespace {

// The least-squares slope of the raw gyro over [begin, end] (IMU time), rad/s².
Eigen::Vector3d MeanAngularAcceleration(const ImuLog& log, int64_t begin_ns, int64_t end_ns) {
  const SensorSeries& g = log.gyro_rad_s();
  double st = 0, stt = 0;
  Eigen::Vector3d sw = Eigen::Vector3d::Zero(), stw = Eigen::Vector3d::Zero();
  int count = 0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (g.t_ns[i] < begin_ns || g.t_ns[i] > end_ns) continue;
    const double t = (g.t_ns[i] - begin_ns) * 1e-9;
    st += t;
    stt += t * t;
    sw += g.values[i];
    stw += t * g.values[i];
    ++count;
  }
  const double denominator = count * stt - st * st;
  if (count < 3 || denominator <= 0) return Eigen::Vector3d::Zero();
  return (count * stw - st * sw) / denominator;
}

}  // namespace

Eigen::Vector3d ValleyBiasPerMs(const ImuLog& log, const Exposure& exposure, int64_t offset_ns) {
  return -1e-3 *
         MeanAngularAcceleration(log, exposure.start_ns - offset_ns, exposure.end_ns() - offset_ns);
}

CalibrationValleyResult WalkCalibrationValley(
    const CountedObjective& fine, const CountedObjective& judge,
    const CountedObjective& autocorrelation, const SearchSpace& space,
    const Eigen::Vector3d& bias_centre_rad_s, const ImuLog& log, const Exposure& exposure,
    const MotionParameters& start, const CalibrationValleyOptions& options) {
  auto fit_cost = [&](const MotionParameters& p) {
    if (!space.BiasWithinBound(p) || !space.OffsetWithinRange(p))
      return std::numeric_limits<double>::infinity();
    return fine.Cost(p) + space.BiasPriorCost(p, bias_centre_rad_s);
  };
  ValleyWalkOptions o = options.walk;
  o.bias_per_ms = ValleyBiasPerMs(log, exposure, start.time_offset_ns);
  const ValleyWalkResult walk = WalkOffsetValley(
      fit_cost, [&](const MotionParameters& p) { return judge.Cost(p); }, start, o);
  CalibrationValleyResult out;
  out.parameters = start;
  out.profile = walk.profile;
  if (walk.parameters.time_offset_ns != start.time_offset_ns &&
      (!options.gate || autocorrelation.Cost(walk.parameters) <= autocorrelation.Cost(start))) {
    out.shift_ms = (walk.parameters.time_offset_ns - start.time_offset_ns) * 1e-6;
    out.parameters = walk.parameters;
  }
  return out;
}

}  // namespace unshake
