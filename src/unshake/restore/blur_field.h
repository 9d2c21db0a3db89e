// The forward model of a kernel field: what restore inverts and the simulator must agree with.
#pragma once

#include <opencv2/core.hpp>

#include "unshake/kernel/kernel_field.h"

namespace unshake {

// B = Σ_r w_r · (k_r ⊛ L): each tile's kernel applied to the latent, blended with the same
// partition of unity restore uses. Outside the frame the latent is replicated.
cv::Mat ApplyKernelField(const cv::Mat& latent, const KernelField& field);

// The efficient-filter-flow operator (Nagy & O'Leary; Hirsch et al. 2010) with zero outside
// the frame: A x = Σ_r k_r ⊛ (w_r · x), and its exact adjoint Aᵀ y = Σ_r w_r · (k_r ⋆ y),
// both by direct convolution (reference implementations for tests and iterative solvers).
cv::Mat ApplyEff(const cv::Mat& latent, const KernelField& field);
cv::Mat ApplyEffAdjoint(const cv::Mat& blurred, const KernelField& field);

}  // namespace unshake
