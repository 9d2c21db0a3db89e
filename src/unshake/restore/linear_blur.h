// Real-time Gaussian-prior deconvolution of one uniform (linear or coded) blur over a whole
// frame: one FFT solve per channel on a padded canvas, with the plan, the kernel's spectrum
// and the prior cached for the frame size, and frame borders that do not ring: the canvas
// around the frame holds what neighbouring frames saw there (or a reflection), and only its
// outer band, far from the frame, is faded to make it periodic.
#pragma once

#include <opencv2/core.hpp>
#include <string>

#include "unshake/image/fft.h"

namespace unshake {

struct LinearDeblurOptions {
  double noise_sigma = -1;            // linear light; < 0: estimated from each frame
  double regularization = -1;         // λ of the prior; < 0: chosen from the noise
  double second_order_weight = 0.25;  // Levin et al.'s second-derivative filters against the first
  int taper_px = 24;                  // outer band of the canvas faded to make it periodic
  int margin_px = 8;                  // extra canvas beyond kernel extent + taper
  // Conjugate-gradient refinements (0: the direct solve only). They solve the same Gaussian-
  // prior problem with the data term only where the canvas was observed (the frame and what
  // neighbours saw), so unseen surroundings are left to the prior instead of ringing into the
  // frame; preconditioned by the direct solve, 2 FFTs per iteration and channel.
  int iterations = 0;
  // Sparse-gradient refinement after that (restore/linear_sparse.h): half-quadratic splitting
  // with a hyper-Laplacian prior, the unobserved canvas refilled from the latent; `sparse_steps`
  // β steps (0: none) of `sparse_iterations` rounds, 4 FFTs per round and channel. It removes
  // the faint echoes the Gaussian prior leaves a code-length beside strong edges.
  int sparse_steps = 0;
  int sparse_iterations = 1;
  double sparse_alpha = 1;    // 1: total variation (measured best, docs/robot.md)
  double sparse_weight = -1;  // w of w/2 ‖M(k⊛x − y)‖² + Σ |∇x|^α; < 0: from the noise
  void Validate() const;
};

struct LinearDeblurSummary {
  double noise_sigma = 0;
  double regularization = 0;
  cv::Size canvas;
  double observed_border_fraction = 0;  // of the canvas outside the frame, seen by other frames
  int iterations = 0;                   // conjugate-gradient iterations run (per channel, max)
  double sparse_weight = 0;             // of the sparse refinement (0: none ran)
  double relative_residual = 0;         // of the last channel's normal equations, after them
  std::string note;
};

struct LinearDeblurResult {
  cv::Mat latent;  // the frame's size and type
  LinearDeblurSummary summary;
};

// λ for the Gaussian prior from the noise level in linear light (tuned in docs/robot.md).
double LinearDeblurRegularization(double noise_sigma);

class LinearDeblurrer {
 public:
  // Prepares the FFT plan, the kernel's transfer function and the prior for frames of
  // `frame_size` blurred by `kernel` (B = L ⊛ k, CV_32FC1, odd sizes).
  LinearDeblurrer(cv::Size frame_size, const cv::Mat& kernel,
                  const LinearDeblurOptions& options = {});

  cv::Size frame_size() const { return frame_size_; }
  cv::Size canvas_size() const { return canvas_size_; }
  // Where the frame sits in the canvas.
  cv::Rect frame_rect() const { return frame_rect_; }

  // Restores a linear CV_32FC1/CV_32FC3 frame; its surroundings are reflected.
  LinearDeblurResult Deblur(const cv::Mat& blurred) const;

  // The same with a canvas_size() image holding the frame at frame_rect() and, where the
  // CV_8UC1 `observed` mask is non-zero, what other frames saw around it. Unobserved canvas
  // pixels are filled by reflecting the frame.
  LinearDeblurResult DeblurCanvas(const cv::Mat& canvas, const cv::Mat& observed) const;

 private:
  LinearDeblurResult Solve(cv::Mat canvas, const cv::Mat& observed, double observed_fraction) const;

  void Refine(const cv::Mat& y, const cv::Mat& observed, float lambda, ComplexBuffer& X,
              LinearDeblurSummary& summary) const;

  cv::Size frame_size_, canvas_size_;
  cv::Rect frame_rect_;
  LinearDeblurOptions options_;
  const RealFft2d* fft_ = nullptr;
  ComplexBuffer otf_;          // K
  ComplexBuffer otf_conj_;     // conj(K)
  RealBuffer gradient_power_;  // |Dx|²+|Dy|²
  RealBuffer otf_power_;       // |K|²
  RealBuffer prior_power_;     // |Dx|²+|Dy|² + w (|Dxx|²+|Dyy|²+2|Dxy|²)
};

}  // namespace unshake
