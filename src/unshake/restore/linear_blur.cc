#include "unshake/restore/linear_blur.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "unshake/image/convolve.h"
#include "unshake/restore/linear_sparse.h"
#include "unshake/restore/noise.h"
#include "unshake/restore/window_solvers.h"
#include "unshake/util/errors.h"

namespace unshake {

void LinearDeblurOptions::Validate() const {
  Require(!std::isnan(noise_sigma) && noise_sigma < 0.5,
          "linear deblur: noise sigma must be < 0.5");
  Require(!std::isnan(regularization), "linear deblur: regularization is NaN");
  Require(second_order_weight >= 0, "linear deblur: second-order weight must be >= 0");
  Require(taper_px >= 1 && margin_px >= 0, "linear deblur: taper >= 1 px, margin >= 0 px");
  Require(iterations >= 0 && iterations <= 500, "linear deblur: iterations must be in [0, 500]");
  Require(
      sparse_steps >= 0 && sparse_steps <= 20 && sparse_iterations >= 1 && sparse_iterations <= 20,
      "linear deblur: sparse steps in [0, 20], sparse iterations in [1, 20]");
  Require(sparse_alpha > 0 && sparse_alpha <= 1, "linear deblur: sparse alpha must be in (0, 1]");
  // (<= 0: from the noise; the default is 1/(30σ² + 5e-5) <= 2e4)
  Require(std::isfinite(sparse_weight) && sparse_weight <= 1e9,
          "linear deblur: sparse weight must be finite and <= 1e9");
}

double LinearDeblurRegularization(double noise_sigma) {
  return 600.0 * noise_sigma * noise_sigma + 5e-4;
}

namespace {

// Half-extent of a kernel's support about its centre pixel, per axis.
cv::Size KernelReach(const cv::Mat& kernel) {
  const int cx = kernel.cols / 2, cy = kernel.rows / 2;
  int rx = 0, ry = 0;
  for (int y = 0; y < kernel.rows; ++y) {
    for (int x = 0; x < kernel.cols; ++x) {
      if (kernel.at<float>(y, x) != 0) {
        rx = std::max(rx, std::abs(x - cx));
        ry = std::max(ry, std::abs(y - cy));
      }
    }
  }
  return {rx, ry};
}

}  // namespace

LinearDeblurrer::LinearDeblurrer(cv::Size frame_size, const cv::Mat& kernel,
                                 const LinearDeblurOptions& options)
    : frame_size_(frame_size), options_(options) {
  options.Validate();
  Require(frame_size.width > 0 && frame_size.height > 0, "linear deblur: empty frame size");
  Require(kernel.type() == CV_32FC1 && kernel.rows % 2 == 1 && kernel.cols % 2 == 1,
          "linear deblur: kernel must be CV_32FC1 with odd sizes");
  const cv::Size reach = KernelReach(kernel);
  // Pad by the kernel's reach (what the frame's border pixels saw), then a free margin, then
  // the faded band. Directions the kernel does not reach get only margin and band.
  const int pad_x = reach.width + options.margin_px + options.taper_px;
  const int pad_y = reach.height + options.margin_px + options.taper_px;
  canvas_size_ = {FastFftSize(std::max(frame_size.width + 2 * pad_x, kernel.cols)),
                  FastFftSize(std::max(frame_size.height + 2 * pad_y, kernel.rows))};
  frame_rect_ = {(canvas_size_.width - frame_size.width) / 2,
                 (canvas_size_.height - frame_size.height) / 2, frame_size.width,
                 frame_size.height};
  fft_ = &RealFft2d::Get(canvas_size_.height, canvas_size_.width);
  otf_ = KernelSpectrum(kernel, canvas_size_.height, canvas_size_.width);
  const ComplexBuffer& otf = otf_;
  gradient_power_ = GradientPower(canvas_size_.height, canvas_size_.width);
  const RealBuffer& g = gradient_power_;
  const RealBuffer c = CurvaturePower(canvas_size_.height, canvas_size_.width);
  otf_conj_.resize(otf.size());
  otf_power_.resize(otf.size());
  prior_power_.resize(otf.size());
  const float w = static_cast<float>(options.second_order_weight);
  for (std::size_t i = 0; i < otf.size(); ++i) {
    otf_conj_[i] = std::conj(otf[i]);
    otf_power_[i] = std::norm(otf[i]);
    prior_power_[i] = g[i] + w * c[i];
  }
}

LinearDeblurResult LinearDeblurrer::Deblur(const cv::Mat& blurred) const {
  Require(blurred.size() == frame_size_, "linear deblur: frame size differs from the prepared one");
  Require(blurred.type() == CV_32FC1 || blurred.type() == CV_32FC3,
          "linear deblur: frames must be CV_32FC1 or CV_32FC3");
  cv::Mat canvas;
  cv::copyMakeBorder(blurred, canvas, frame_rect_.y,
                     canvas_size_.height - frame_rect_.y - frame_size_.height, frame_rect_.x,
                     canvas_size_.width - frame_rect_.x - frame_size_.width, cv::BORDER_REFLECT);
  cv::Mat observed = cv::Mat::zeros(canvas_size_, CV_8U);
  observed(frame_rect_).setTo(255);
  return Solve(canvas, observed, 0.0);
}

LinearDeblurResult LinearDeblurrer::DeblurCanvas(const cv::Mat& canvas,
                                                 const cv::Mat& observed) const {
  Require(canvas.size() == canvas_size_ && observed.size() == canvas_size_,
          "linear deblur: canvas or mask size differs from canvas_size()");
  Require(canvas.type() == CV_32FC1 || canvas.type() == CV_32FC3,
          "linear deblur: canvas must be CV_32FC1 or CV_32FC3");
  Require(observed.type() == CV_8UC1, "linear deblur: mask must be CV_8UC1");
  cv::Mat filled;
  cv::copyMakeBorder(canvas(frame_rect_), filled, frame_rect_.y,
                     canvas_size_.height - frame_rect_.y - frame_size_.height, frame_rect_.x,
                     canvas_size_.width - frame_rect_.x - frame_size_.width, cv::BORDER_REFLECT);
  canvas.copyTo(filled, observed);
  canvas(frame_rect_).copyTo(filled(frame_rect_));
  cv::Mat outside = observed.clone();
  outside(frame_rect_).setTo(0);
  const double border = canvas_size_.area() - frame_size_.area();
  cv::Mat mask = observed.clone();
  mask(frame_rect_).setTo(255);
  return Solve(filled, mask, border > 0 ? cv::countNonZero(outside) / border : 0.0);
}

// Preconditioned conjugate gradients on the normal equations of
//   min_x |M (k ⊛ x - y)|² + λ xᵀ P x   (M: observed pixels),
// all in the Fourier domain: X (the spectrum of x) starts as the direct solve, the
// preconditioner is 1 / (|K|² + λ P), and applying the operator takes one inverse and one
// forward FFT. Inner products of real images are half-spectrum sums (Parseval).
void LinearDeblurrer::Refine(const cv::Mat& y, const cv::Mat& observed, float lambda,
                             ComplexBuffer& X, LinearDeblurSummary& summary) const {
  const int rows = canvas_size_.height, cols = canvas_size_.width, half = cols / 2 + 1;
  const std::size_t n = X.size();
  const float inv_n = 1.0f / (static_cast<float>(rows) * cols);
  std::vector<float> weight(half, 2.0f);
  weight[0] = 1.0f;
  if (cols % 2 == 0) weight[half - 1] = 1.0f;
  auto dot = [&](const ComplexBuffer& a, const ComplexBuffer& b) {
    double sum = 0;
    for (int v = 0; v < rows; ++v) {
      const std::size_t o = static_cast<std::size_t>(v) * half;
      for (int u = 0; u < half; ++u) {
        sum += weight[u] * (a[o + u].real() * b[o + u].real() + a[o + u].imag() * b[o + u].imag());
      }
    }
    return sum;
  };
  RealBuffer real(static_cast<std::size_t>(rows) * cols);
  ComplexBuffer tmp(n);
  std::vector<float> mask(real.size());
  for (int r = 0; r < rows; ++r) {
    const uint8_t* m = observed.ptr<uint8_t>(r);
    for (int x = 0; x < cols; ++x)
      mask[static_cast<std::size_t>(r) * cols + x] = m[x] ? inv_n : 0.0f;
  }
  // out = conj(K) F(M F⁻¹(K in)) + λ P in
  auto apply = [&](const ComplexBuffer& in, ComplexBuffer& out) {
    for (std::size_t i = 0; i < n; ++i) tmp[i] = std::conj(otf_conj_[i]) * in[i];
    fft_->Inverse(tmp.data(), real.data());
    for (std::size_t i = 0; i < real.size(); ++i) real[i] *= mask[i];
    fft_->Forward(real.data(), out.data());
    for (std::size_t i = 0; i < n; ++i)
      out[i] = otf_conj_[i] * out[i] + lambda * prior_power_[i] * in[i];
  };
  // b = conj(K) F(M y)
  ComplexBuffer b(n), r(n), z(n), p(n), q(n);
  for (int row = 0; row < rows; ++row) {
    const float* src = y.ptr<float>(row);
    for (int x = 0; x < cols; ++x) {
      const std::size_t i = static_cast<std::size_t>(row) * cols + x;
      real[i] = mask[i] > 0 ? src[x] : 0.0f;
    }
  }
  fft_->Forward(real.data(), b.data());
  for (std::size_t i = 0; i < n; ++i) b[i] *= otf_conj_[i];
  const double b_norm = std::sqrt(std::max(dot(b, b), 1e-300));
  apply(X, q);
  for (std::size_t i = 0; i < n; ++i) r[i] = b[i] - q[i];
  auto precondition = [&](const ComplexBuffer& in, ComplexBuffer& out) {
    for (std::size_t i = 0; i < n; ++i) out[i] = in[i] / (otf_power_[i] + lambda * prior_power_[i]);
  };
  precondition(r, z);
  p = z;
  double rz = dot(r, z);
  int it = 0;
  for (; it < options_.iterations; ++it) {
    apply(p, q);
    const double pq = dot(p, q);
    if (!(pq > 0)) break;
    const float alpha = static_cast<float>(rz / pq);
    for (std::size_t i = 0; i < n; ++i) {
      X[i] += alpha * p[i];
      r[i] -= alpha * q[i];
    }
    if (std::sqrt(dot(r, r)) < 1e-7 * b_norm) {
      ++it;
      break;
    }
    precondition(r, z);
    const double rz_next = dot(r, z);
    const float beta = static_cast<float>(rz_next / rz);
    rz = rz_next;
    for (std::size_t i = 0; i < n; ++i) p[i] = z[i] + beta * p[i];
  }
  summary.iterations = std::max(summary.iterations, it);
  summary.relative_residual = std::sqrt(dot(r, r)) / b_norm;
}

LinearDeblurResult LinearDeblurrer::Solve(cv::Mat canvas, const cv::Mat& observed,
                                          double observed_fraction) const {
  LinearDeblurResult result;
  LinearDeblurSummary& s = result.summary;
  s.canvas = canvas_size_;
  s.observed_border_fraction = observed_fraction;
  s.noise_sigma =
      options_.noise_sigma >= 0 ? options_.noise_sigma : EstimateNoiseSigma(canvas(frame_rect_));
  s.regularization = options_.regularization >= 0 ? options_.regularization
                                                  : LinearDeblurRegularization(s.noise_sigma);
  const int rows = canvas_size_.height, cols = canvas_size_.width;
  const int taper = options_.taper_px;
  // The fade of the outer band: a raised cosine from the canvas edge inwards.
  auto ramp = [taper](int i, int n) {
    const int d = std::min(i, n - 1 - i);
    if (d >= taper) return 1.0f;
    return static_cast<float>(0.5 - 0.5 * std::cos(std::numbers::pi * (d + 0.5) / taper));
  };
  std::vector<float> rx(cols), ry(rows);
  for (int x = 0; x < cols; ++x) rx[x] = ramp(x, cols);
  for (int y = 0; y < rows; ++y) ry[y] = ramp(y, rows);

  const int nch = canvas.channels();
  std::vector<cv::Mat> channels;
  cv::split(canvas, channels);
  RealBuffer data(static_cast<std::size_t>(rows) * cols);
  ComplexBuffer spectrum(fft_->spectrum_size());
  const float lambda = static_cast<float>(s.regularization);
  const float scale = 1.0f / (static_cast<float>(rows) * cols);
  std::vector<cv::Mat> out(nch);
  // The direct solve sees the reflected fill of unobserved pixels; the refinement does not, nor
  // the faded band (so that nothing observed wraps around the periodic canvas).
  cv::Mat data_mask = cv::Mat::zeros(canvas_size_, CV_8U);
  const bool sparse = options_.sparse_steps > 0;
  if (options_.iterations > 0 || sparse) {
    const cv::Rect inner(taper, taper, cols - 2 * taper, rows - 2 * taper);
    observed(inner).copyTo(data_mask(inner));
  }
  std::vector<float> sparse_mask;
  SparseCanvasSetup sparse_setup;
  if (sparse) {
    sparse_mask.resize(data.size());
    for (int y = 0; y < rows; ++y) {
      const uint8_t* m = data_mask.ptr<uint8_t>(y);
      for (int x = 0; x < cols; ++x)
        sparse_mask[static_cast<std::size_t>(y) * cols + x] = m[x] ? 1 : 0;
    }
    s.sparse_weight =
        options_.sparse_weight > 0 ? options_.sparse_weight : SparseCanvasWeight(s.noise_sigma);
    sparse_setup = {.fft = fft_,
                    .otf = &otf_,
                    .gradient_power = &gradient_power_,
                    .observed = sparse_mask.data(),
                    .data_weight = s.sparse_weight,
                    .alpha = options_.sparse_alpha,
                    .steps = options_.sparse_steps,
                    .iterations_per_step = options_.sparse_iterations};
  }
  for (int c = 0; c < nch; ++c) {
    const cv::Scalar mean_s = cv::mean(channels[c]);
    const float mean = static_cast<float>(mean_s[0]);
    for (int y = 0; y < rows; ++y) {
      const float* src = channels[c].ptr<float>(y);
      float* dst = data.data() + static_cast<std::size_t>(y) * cols;
      const float fy = ry[y];
      for (int x = 0; x < cols; ++x) {
        const float a = fy * rx[x];
        dst[x] = a * src[x] + (1 - a) * mean;
      }
    }
    fft_->Forward(data.data(), spectrum.data());
    const std::size_t n = spectrum.size();
    // Direct solve: X = conj(K) Y / (|K|² + λ P). (At DC |K|² = 1 and P = 0: the mean is kept.)
    for (std::size_t i = 0; i < n; ++i) {
      spectrum[i] *= otf_conj_[i] / (otf_power_[i] + lambda * prior_power_[i]);
    }
    if (options_.iterations > 0) {
      Refine(channels[c], data_mask, lambda, spectrum, s);
    }
    for (std::size_t i = 0; i < n; ++i) spectrum[i] *= scale;
    fft_->Inverse(spectrum.data(), data.data());
    if (sparse) {  // (split channels are continuous canvas-sized images)
      SparseCanvasRefine(sparse_setup, channels[c].ptr<float>(), data.data());
    }
    out[c].create(frame_size_, CV_32F);
    for (int y = 0; y < frame_size_.height; ++y) {
      const float* src =
          data.data() + static_cast<std::size_t>(y + frame_rect_.y) * cols + frame_rect_.x;
      std::copy(src, src + frame_size_.width, out[c].ptr<float>(y));
    }
  }
  cv::merge(out, result.latent);
  std::ostringstream note;
  note << "Gaussian prior, lambda " << s.regularization << ", canvas " << cols << "x" << rows
       << ", " << static_cast<int>(std::lround(100 * observed_fraction))
       << "% of the border seen by other frames";
  if (options_.iterations > 0) {
    note << ", " << s.iterations << " CG iterations (residual " << s.relative_residual << ")";
  }
  if (sparse) {
    note << ", sparse-gradient refinement (alpha " << options_.sparse_alpha << ", weight "
         << s.sparse_weight << ", " << options_.sparse_steps << "x" << options_.sparse_iterations
         << " rounds)";
  }
  s.note = note.str();
  return result;
}

}  // namespace unshake
