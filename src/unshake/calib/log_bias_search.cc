#include "unshake/calib/log_bias_search.h"

#include "unshake/util/errors.h"

namespace unshake {

void LogBiasSearchOptions::Validate() const {
  Require(min_span_ns >= 0 && min_drift_px >= 0,
          "the log bias's minimum span and drift must not be negative");
  Require(scan_reach_ns >= 0 && scan_step_ns > 0,
          "the log bias's offset scan needs a non-negative reach and a positive step");
}

bool SearchFromLogBias(const LogBias& log_bias, const SearchSpace& space,
                       const LogBiasSearchOptions& options) {
  const Eigen::Vector3d change = log_bias.bias_rad_s - space.given.gyro_bias_rad_s;
  return options.enabled && space.fit_bias && log_bias.usable &&
         space.DriftPx(change) >= options.min_drift_px &&
         change.cwiseAbs().maxCoeff() <= space.max_bias_rad_s;
}

MotionParameters ScanOffsetAtSettledBias(const CountedObjective& judge, const SearchSpace& space,
                                         const MotionParameters& from,
                                         const LogBiasSearchOptions& options) {
  MotionParameters best = from;
  double lowest = judge.Cost(from);
  const int64_t reach = options.scan_reach_ns / options.scan_step_ns;
  for (int64_t i = -reach; i <= reach; ++i) {
    MotionParameters p = from;
    p.time_offset_ns += i * options.scan_step_ns;
    if (i == 0 || !space.OffsetWithinRange(p)) continue;
    const double cost = judge.Cost(p);
    if (cost < lowest) {
      lowest = cost;
      best = p;
    }
  }
  return best;
}

}  // namespace unshake
