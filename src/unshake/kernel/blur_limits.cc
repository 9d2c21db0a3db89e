#include "unshake/kernel/blur_limits.h"

#include <cmath>
#include <string>

#include "unshake/util/errors.h"
#include "unshake/util/memory_budget.h"

namespace unshake {

static std::string Px(double v) { return std::to_string(static_cast<long long>(std::ceil(v))); }

bool BlurWithinLimits(const Trajectory& trajectory) {
  for (const auto& d : trajectory.displacement_px) {
    if (!std::isfinite(d.x()) || !std::isfinite(d.y())) return false;
  }
  return trajectory.MaxExtentPx() <= kMaxBlurExtentPx;
}

void RequireBlurWithinLimits(const Trajectory& trajectory) {
  for (const auto& d : trajectory.displacement_px) {
    Require(std::isfinite(d.x()) && std::isfinite(d.y()),
            "the motion moves the image by a non-finite number of px (check the gyro log's "
            "rates, the camera's fx/cx/cy, --gyro-bias, --depth and --rotation-centre)");
  }
  const double extent_px = trajectory.MaxExtentPx();
  Require(extent_px <= kMaxBlurExtentPx,
          "the motion blurs the image by " +
              (extent_px < 1e15 ? Px(extent_px) : std::string("more than 1e15")) +
              " px, over the limit of " + Px(kMaxBlurExtentPx) +
              " px (check the gyro log's units, the camera's fx, --gyro-bias, --depth and "
              "--rotation-centre)");
}

// Bytes of one kernel of `extent_px` (the field stores every kernel at the largest one's size).
static double KernelBytes(double extent_px) {
  const double side = 2 * (std::ceil(extent_px) + 1) + 1;
  return side * side * sizeof(float);
}

double KernelFieldTilesWithinBudget(double extent_px) {
  return kKernelFieldBudgetShare * MemoryBudgetBytes() / KernelBytes(extent_px);
}

void RequireKernelFieldWithinBudget(int tiles, double extent_px) {
  const double bytes = static_cast<double>(tiles) * KernelBytes(extent_px);
  const double budget = kKernelFieldBudgetShare * MemoryBudgetBytes();
  Require(bytes <= budget, "the kernel field would take " + Px(bytes / (1 << 20)) + " MB (" +
                               std::to_string(tiles) + " tiles of " + Px(extent_px) +
                               " px blur), over its " + Px(budget / (1 << 20)) +
                               " MB share of the " + MemoryBudgetText());
}

}  // namespace unshake
