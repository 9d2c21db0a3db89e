#include "unshake/calib/log_bias.h"

#include "unshake/util/errors.h"

namespace unshake {

LogBias EstimateLogBias(const ImuLog& log, int64_t min_span_ns) {
  Require(min_span_ns >= 0, "log bias: the minimum span must not be negative");
  const SensorSeries& g = log.gyro_rad_s();
  LogBias out;
  out.span_s = (log.end_ns() - log.begin_ns()) * 1e-9;
  if (out.span_s <= 0) return out;
  Eigen::Vector3d integral = Eigen::Vector3d::Zero();
  for (std::size_t i = 1; i < g.size(); ++i) {
    integral += 0.5 * (g.values[i] + g.values[i - 1]) * ((g.t_ns[i] - g.t_ns[i - 1]) * 1e-9);
  }
  out.bias_rad_s = integral / out.span_s;
  out.usable = log.end_ns() - log.begin_ns() >= min_span_ns;
  return out;
}

}  // namespace unshake
