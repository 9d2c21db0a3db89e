#include "unshake/guard/log_consistency.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <memory>
#include <stdexcept>

#include "unshake/calib/blur_objective.h"

namespace unshake {

std::vector<double> LogConsistencyOptions::ShiftsMs() const {
  std::vector<double> shifts = near_shifts_ms;
  for (double s = far_shift_ms; s <= far_span_ms + 1e-9; s += far_step_ms) {
    shifts.push_back(-s);
    shifts.push_back(s);
  }
  return shifts;
}

LogConsistency CheckLogConsistency(const cv::Mat& blurred, const ImuLog& log, const Camera& camera,
                                   const Exposure& exposure, const Eigen::Vector3d& gyro_bias_rad_s,
                                   const LogConsistencyOptions& options) {
  LogConsistency r;
  // A photo with no patch to score (a bright sky, a tiny photo) is not measured: the guard
  // then does not keep the input, and the photo is restored.
  std::unique_ptr<BlurObjective> made;
  try {
    made = std::make_unique<BlurObjective>(blurred, log, camera, exposure, options.objective);
  } catch (const std::invalid_argument&) {
    return r;
  }
  const BlurObjective& objective = *made;
  if (objective.patches() == 0) return r;
  MotionParameters p;
  p.time_offset_ns = camera.time_offset_ns;
  p.gyro_bias_rad_s = gyro_bias_rad_s;
  p.readout_ns = exposure.readout_ns;
  p.cam_from_imu = camera.cam_from_imu;
  r.cost_at_given = objective.Cost(p);
  if (!std::isfinite(r.cost_at_given)) return r;
  r.best_cost = r.worst_cost = r.cost_at_given;
  r.best_far_cost = r.best_near_cost = std::numeric_limits<double>::infinity();
  // The shifts the log covers, scored in parallel (each score is independent; the reduction
  // below runs in their order, so the result does not depend on the schedule).
  std::vector<double> shifts_ms;
  std::vector<int64_t> offsets_ns;
  for (double shift_ms : options.ShiftsMs()) {
    const int64_t offset = p.time_offset_ns + static_cast<int64_t>(std::llround(shift_ms * 1e6));
    if (offset >= objective.MinOffsetNs() && offset <= objective.MaxOffsetNs()) {
      shifts_ms.push_back(shift_ms);
      offsets_ns.push_back(offset);
    }
  }
  std::vector<double> shifted(shifts_ms.size());
  std::exception_ptr failure;  // an exception must not leave the OpenMP loop: rethrown after it
#pragma omp parallel for schedule(dynamic)
  for (std::size_t i = 0; i < shifts_ms.size(); ++i) {
    MotionParameters q = p;
    q.time_offset_ns = offsets_ns[i];
    try {
      shifted[i] = objective.Cost(q);
    } catch (...) {
#pragma omp critical(unshake_log_consistency_failure)
      if (!failure) failure = std::current_exception();
    }
  }
  if (failure) std::rethrow_exception(failure);
  std::vector<double> costs = {r.cost_at_given}, far_costs;
  for (std::size_t i = 0; i < shifts_ms.size(); ++i) {
    const double cost = shifted[i], shift_ms = shifts_ms[i];
    if (!std::isfinite(cost)) continue;
    costs.push_back(cost);
    const bool far = std::fabs(shift_ms) >= options.far_shift_ms;
    if (far) far_costs.push_back(cost);
    double& best_of_kind = far ? r.best_far_cost : r.best_near_cost;
    best_of_kind = std::min(best_of_kind, cost);
    if (cost < r.best_cost) r.best_cost = cost, r.best_shift_ms = shift_ms;
    r.worst_cost = std::max(r.worst_cost, cost);
  }
  if (costs.size() < 3 || !std::isfinite(r.best_far_cost)) return r;  // no other moment to compare
  std::nth_element(costs.begin(), costs.begin() + costs.size() / 2, costs.end());
  r.median_cost = costs[costs.size() / 2];
  r.measured = true;
  std::nth_element(far_costs.begin(), far_costs.begin() + far_costs.size() / 2, far_costs.end());
  r.median_far_cost = far_costs[far_costs.size() / 2];
  const double spread = std::max(0.0, r.median_cost - r.best_far_cost);
  r.far_refused = r.cost_at_given > r.best_far_cost + options.tolerance * spread;
  // The near rule's allowance from the other moments alone: where the log is short (a second
  // or two), the near offsets are most of the costs, their median sits below every other
  // moment's, and any near offset a hair better would refuse the right log.
  const double far_spread = std::max(0.0, r.median_far_cost - r.best_far_cost);
  r.near_refused = r.cost_at_given > r.best_near_cost + options.near_tolerance * far_spread;
  r.consistent = !r.far_refused && !r.near_refused;
  return r;
}

}  // namespace unshake
