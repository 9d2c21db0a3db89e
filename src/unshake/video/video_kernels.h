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

// `translation` must be on the field's grid; a default (empty) field means rotation only.
KernelField BuildVideoKernelField(const CameraMotion& rotation, const Camera& camera,
                                  const Exposure& exposure, cv::Size grid,
                                  const TranslationField& translation = {});

}  // namespace unshake
