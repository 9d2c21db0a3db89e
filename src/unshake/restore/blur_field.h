// The forward model of a kernel field: what restore inverts and the simulator must agree with.
#pragma once

#include <opencv2/core.hpp>

#include "unshake/kernel/kernel_field.h"

namespace unshake {

// B = Σ_r w_r · (k_r ⊛ L): each tile's kernel applied to the latent, blended with the same
// partition of unity restore uses. Outside the frame the latent is replicated.
cv::Mat ApplyKernelField(const cv::Mat& latent, const KernelField& field);

}  // namespace unshake
