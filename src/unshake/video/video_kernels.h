// The kernel field of one video frame (GyroDVD's decomposed model): per tile, the gyro's
// rotation with rolling shutter (trajectory.h), plus the translation the flow found, spread
// linearly over the row's exposure and centred on the frame's t_ref: d(t) += v·(t − t_ref).
#pragma once

#include "unshake/kernel/kernel_field.h"
#include "unshake/video/flow_translation.h"

namespace unshake {

// The tile grid a frame's kernels and translation share: the finer of what the rotation needs
// (ChooseTileGrid) and tiles of about `tile_px`.
cv::Size VideoTileGrid(const CameraMotion& rotation, const Camera& camera, const Exposure& exposure,
                       int tile_px);

// Each tile centre's trajectory, row-major. `translation` must be on the grid; a default
// (empty) field means rotation only. A tile whose motion reaches beyond `max_extent_px` gets
// only a coarse trajectory marked infinite (MaxExtentPx says so), so that an absurd log costs
// no memory.
std::vector<Trajectory> VideoTrajectories(const CameraMotion& rotation, const Camera& camera,
                                          const Exposure& exposure, cv::Size grid,
                                          const TranslationField& translation,
                                          double max_extent_px);

// The largest displacement of any trajectory (+infinity where one is not finite).
double MaxExtentPx(const std::vector<Trajectory>& trajectories);

// The field of those trajectories. Throws std::invalid_argument where a displacement exceeds
// `max_extent_px` (a kernel would not fit in memory or in the frame).
KernelField RasterizeVideoField(const Camera& camera, cv::Size grid,
                                const std::vector<Trajectory>& trajectories, double max_extent_px);

// Both steps, with kernels up to the frame's smaller side.
KernelField BuildVideoKernelField(const CameraMotion& rotation, const Camera& camera,
                                  const Exposure& exposure, cv::Size grid,
                                  const TranslationField& translation = {});

}  // namespace unshake
