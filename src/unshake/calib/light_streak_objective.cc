#include "unshake/calib/light_streak_objective.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#include "unshake/kernel/psf.h"
#include "unshake/kernel/trajectory.h"
#include "unshake/util/errors.h"

namespace unshake {

KernelAt MotionKernelAt(const CameraMotion& motion, const Camera& camera,
                        const Exposure& exposure) {
  return [&motion, camera, exposure](const Eigen::Vector2d& pixel) {
    Trajectory trajectory = DenseTrajectory(motion, camera, exposure, pixel, 0.25);
    trajectory.ShiftBy(trajectory.MeanPx());
    return RasterizePsf(trajectory);
  };
}

LightStreakObjective::LightStreakObjective(const cv::Mat& blurred, const ImuLog& log,
                                           const Camera& camera, const Exposure& exposure,
                                           const LightStreakOptions& detect,
                                           const StreakMatchOptions& match)
    : log_(&log), camera_(camera), exposure_(exposure), match_(match) {
  camera.Validate();
  exposure.Validate();
  match.Validate();
  Require(blurred.cols == camera.width && blurred.rows == camera.height,
          "photo size differs from the camera's");
  streaks_ = DetectLightStreaks(blurred, detect);
  confidence_ = LightStreakConfidence(streaks_);
}

LightStreakScore LightStreakObjective::Score(const MotionParameters& parameters) const {
  LightStreakScore score;
  if (streaks_.empty()) return score;
  score.cost = std::numeric_limits<double>::infinity();
  if (parameters.time_offset_ns < MinOffsetNs() || parameters.time_offset_ns > MaxOffsetNs()) {
    return score;
  }
  Exposure exposure = exposure_;
  const std::optional<CameraMotion> motion = MotionForParameters(*log_, exposure, parameters);
  if (!motion) return score;
  return ScoreLightStreaks(streaks_, MotionKernelAt(*motion, camera_, exposure), match_);
}

double LightStreakObjective::Cost(const MotionParameters& parameters) const {
  return Score(parameters).cost;
}

// As BlurObjective's: the offsets for which the log covers the whole exposure.
int64_t LightStreakObjective::MinOffsetNs() const {
  return exposure_.start_ns + exposure_.duration_ns + exposure_.readout_ns - log_->end_ns();
}
int64_t LightStreakObjective::MaxOffsetNs() const { return exposure_.start_ns - log_->begin_ns(); }

MotionParameters FitOffsetOnStreaks(const LightStreakObjective& objective,
                                    const MotionParameters& given, int64_t range_ns,
                                    int64_t step_ns, int* evaluations) {
  const int64_t lo = std::max(given.time_offset_ns - range_ns, objective.MinOffsetNs());
  const int64_t hi = std::min(given.time_offset_ns + range_ns, objective.MaxOffsetNs());
  int count = 0;
  auto cost = [&](double offset_ns) {
    MotionParameters p = given;
    p.time_offset_ns = std::llround(offset_ns);
    ++count;
    return objective.Cost(p);
  };
  MotionParameters best = given;
  double best_cost = std::numeric_limits<double>::infinity();
  for (int64_t d = lo; d <= hi; d += std::max<int64_t>(step_ns, 1)) {
    const double v = cost(static_cast<double>(d));
    if (v < best_cost) best_cost = v, best.time_offset_ns = d;
  }
  if (std::isfinite(best_cost)) {
    const double ratio = (std::sqrt(5.0) - 1) / 2;
    double a = std::max<double>(best.time_offset_ns - step_ns, lo);
    double b = std::min<double>(best.time_offset_ns + step_ns, hi);
    double x1 = b - ratio * (b - a), x2 = a + ratio * (b - a);
    double f1 = cost(x1), f2 = cost(x2);
    while (b - a > 2e5) {  // 0.2 ms
      if (f1 < f2) {
        b = x2, x2 = x1, f2 = f1, x1 = b - ratio * (b - a), f1 = cost(x1);
      } else {
        a = x1, x1 = x2, f1 = f2, x2 = a + ratio * (b - a), f2 = cost(x2);
      }
    }
    const double x = f1 < f2 ? x1 : x2;
    if (std::min(f1, f2) < best_cost) best.time_offset_ns = std::llround(x);
  }
  if (evaluations) *evaluations += count;
  return best;
}

}  // namespace unshake
