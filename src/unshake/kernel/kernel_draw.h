// Pictures of a kernel field, for --kernels and the demo.
#pragma once

#include <opencv2/core.hpp>

#include "unshake/kernel/kernel_field.h"

namespace unshake {

// Draws each tile's kernel (brightness scaled to its maximum, enlarged when small) at its
// tile's centre over a dimmed copy of `background` (linear CV_32F, any channels, or empty for
// black), with the tile grid. Returns a linear CV_32FC3 picture of the field's size.
cv::Mat DrawKernelField(const KernelField& field, const cv::Mat& background = cv::Mat());

// Throws std::invalid_argument where a drawing of width x height px would be over the image
// limit of the memory budget: what DrawKernelField checks, for callers to ask before the work.
void RequireKernelDrawingFits(int width, int height);

}  // namespace unshake
