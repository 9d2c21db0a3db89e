// Sparse-gradient (hyper-Laplacian) refinement of a uniform linear or coded deblur on the padded
// canvas of restore/linear_blur.h. The Gaussian prior leaves faint copies of strong edges where
// a coded kernel's spectrum dips (a code-length beside the letters; docs/robot.md); a prior
// that prefers few, strong gradients removes them. Half-quadratic splitting (Krishnan & Fergus
// 2009) from the Gaussian result, with the canvas's unobserved pixels refilled from the current
// latent each iteration, so that every x-step stays one diagonal solve in the Fourier domain.
#pragma once

#include "unshake/image/fft.h"

namespace unshake {

struct SparseCanvasSetup {
  const RealFft2d* fft = nullptr;
  const ComplexBuffer* otf = nullptr;          // K on the half spectrum
  const RealBuffer* gradient_power = nullptr;  // |Dx|² + |Dy|² on the half spectrum
  const float* observed = nullptr;             // rows x cols, 1 where the canvas holds data, else 0
  double data_weight = 0;                      // w of  w/2 ‖M(k⊛x − y)‖² + Σ |∇x|^α
  double alpha = 1;                            // 1: total variation; < 1: hyper-Laplacian
  int steps = 6;                // β continuation steps, ending at β = (2√2)⁷ ≈ 1448
  int iterations_per_step = 1;  // (refill, shrink, solve) rounds at each β
};

// Refines `x` (the start, rows x cols, FFT-aligned) in place towards the minimum of the energy
// above for the canvas `y` (rows x cols): each round refills y's unobserved pixels with k⊛x,
// shrinks ∇x (exact hyper-Laplacian shrinkage) and solves for x in the Fourier domain;
// 4 FFTs per round.
void SparseCanvasRefine(const SparseCanvasSetup& setup, const float* y, float* x);

// The data weight w from the noise level in linear light (tuned in docs/robot.md).
double SparseCanvasWeight(double noise_sigma);

}  // namespace unshake
