// Limits on the blur a motion may cause, checked before any kernel is rasterized: a gyro log in
// the wrong units, an absurd focal length or bias would otherwise ask for kernels of gigabytes.
#pragma once

#include <cstddef>

#include "unshake/kernel/trajectory.h"

namespace unshake {

// The longest blur (from the kernel's centre, px) unshake restores. DeepGyro's real captures
// reach ~120 px; past this the deconvolution windows alone would take gigabytes per thread.
constexpr double kMaxBlurExtentPx = 1000;
// The share of the memory budget (util/memory_budget.h) all of a kernel field's kernels may
// take, estimated with every kernel at the largest one's size. The real Shield tablet capture at
// 1920×1080 (64×64 tiles, 161 px) is estimated at 1.65 GB and takes less; half of the default
// 4 GB keeps a run under the 4 GB bar. An automatic grid over it is coarsened to fit
// (ChooseTileGrid); a forced one is refused.
constexpr double kKernelFieldBudgetShare = 0.5;

// Whether every displacement of `trajectory` is finite and within kMaxBlurExtentPx.
bool BlurWithinLimits(const Trajectory& trajectory);

// Throws std::invalid_argument, naming the extent and the limit, unless every displacement of
// `trajectory` is finite and within kMaxBlurExtentPx.
void RequireBlurWithinLimits(const Trajectory& trajectory);

// How many kernels of `extent_px` fit kKernelFieldBudgetShare of the memory budget.
double KernelFieldTilesWithinBudget(double extent_px);

// Throws std::invalid_argument unless `tiles` kernels of `extent_px` fit kKernelFieldBudgetShare
// of the memory budget.
void RequireKernelFieldWithinBudget(int tiles, double extent_px);

}  // namespace unshake
