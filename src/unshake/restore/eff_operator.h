// The efficient-filter-flow forward model of a kernel field (Nagy & O'Leary 1998; Hirsch et
// al. 2010), fast: A x = Σ_r k_r ⊛ (w_r · x), one FFT window per tile, and its exact adjoint.
// blur_field.h has the direct-convolution reference; this one is what the global solve uses.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "unshake/image/fft.h"
#include "unshake/kernel/kernel_field.h"

namespace unshake {

// The spectral weights of a per-tile Fourier inverse (data·|K|² + gradient·|D|² +
// curvature·(|Dxx|²+|Dyy|²+2|Dxy|²))⁻¹.
struct EffInverseWeights {
  double data = 1, gradient = 0, curvature = 0;
};

class EffOperator {
 public:
  // The latent covers the frame plus `pad` pixels on each side (zero beyond); the blurred
  // image is the frame. The partition's weights extend past the frame as the edge tiles'.
  explicit EffOperator(const KernelField& field, cv::Size pad = {0, 0});

  cv::Size latent_size() const { return latent_; }
  cv::Size blurred_size() const { return frame_; }
  cv::Size pad() const { return pad_; }

  // CV_32FC1 images of latent_size() / blurred_size(). Not reentrant (shared result buffers);
  // parallel over tiles inside, and the sums run in tile order: independent of the schedule.
  cv::Mat Apply(const cv::Mat& latent) const;
  cv::Mat ApplyAdjoint(const cv::Mat& blurred) const;
  // A symmetric positive definite approximate inverse of data·AᵀA + the prior's normal
  // operator on the latent: Σ_r √w_r · F⁻¹[F(√w_r · r) / (data|K_r|² + ...)] per tile window.
  cv::Mat ApplyInverse(const cv::Mat& residual, const EffInverseWeights& weights) const;

 private:
  struct Tile {
    cv::Rect support;             // where w_r > 0, latent coordinates
    cv::Rect window;              // the FFT window: the support grown by the kernel's radius
    std::vector<float> wx, wy;    // separable weights over the support
    std::vector<float> swx, swy;  // their square roots
    ComplexBuffer otf;
    const RealFft2d* fft = nullptr;
  };
  enum class Pass { kForward, kAdjoint, kInverse };
  cv::Mat Run(const cv::Mat& in, Pass pass, const EffInverseWeights& weights) const;

  cv::Size frame_, pad_, latent_;
  std::vector<Tile> tiles_;
  mutable std::vector<RealBuffer> results_;  // one per tile, window-sized
};

}  // namespace unshake
