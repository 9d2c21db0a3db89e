#include "unshake/restore/eff_operator.h"

#include <algorithm>
#include <cmath>

#include "unshake/image/convolve.h"
#include "unshake/restore/partition.h"
#include "unshake/restore/window_solvers.h"
#include "unshake/util/errors.h"

namespace unshake {

EffOperator::EffOperator(const KernelField& field, cv::Size pad)
    : frame_(field.width(), field.height()),
      pad_(pad),
      latent_(field.width() + 2 * pad.width, field.height() + 2 * pad.height) {
  Require(field.size() > 0, "EFF operator: empty kernel field");
  Require(pad.width >= 0 && pad.height >= 0, "EFF operator: negative padding");
  const Partition partition(field);
  tiles_.resize(field.size());
  results_.resize(field.size());
  for (int ty = 0; ty < field.tiles_y(); ++ty) {
    for (int tx = 0; tx < field.tiles_x(); ++tx) {
      Tile& t = tiles_[ty * field.tiles_x() + tx];
      const cv::Mat& k = field.kernel(tx, ty);
      const cv::Rect s = partition.Window(tx, ty, k).support;  // frame coordinates
      // The edge tiles own the padding: their weight stays 1 past the frame.
      const int x0 = tx == 0 ? -pad.width : s.x, y0 = ty == 0 ? -pad.height : s.y;
      const int x1 = tx == field.tiles_x() - 1 ? frame_.width + pad.width : s.x + s.width;
      const int y1 = ty == field.tiles_y() - 1 ? frame_.height + pad.height : s.y + s.height;
      t.support = cv::Rect(x0 + pad.width, y0 + pad.height, x1 - x0, y1 - y0);
      // The weights are separable and 1 at the tile's centre (the blend band is at most a
      // quarter of the smallest tile), so one row and one column of Weight give them.
      const cv::Rect tr = field.TileRect(tx, ty);
      const int xc = tr.x + tr.width / 2, yc = tr.y + tr.height / 2;
      Require(partition.Weight(tx, ty, xc, yc) == 1.0f, "EFF operator: tile centre weight != 1");
      for (int x = x0; x < x1; ++x) t.wx.push_back(partition.Weight(tx, ty, x, yc));
      for (int y = y0; y < y1; ++y) t.wy.push_back(partition.Weight(tx, ty, xc, y));
      for (float w : t.wx) t.swx.push_back(std::sqrt(w));
      for (float w : t.wy) t.swy.push_back(std::sqrt(w));
      // Linear (not circular) convolution of the support needs support + kernel − 1.
      const int rx = k.cols / 2, ry = k.rows / 2;
      const int cols = EfficientFftSize(t.support.width + 2 * rx);
      const int rows = EfficientFftSize(t.support.height + 2 * ry);
      t.window = cv::Rect(t.support.x - rx, t.support.y - ry, cols, rows);
      t.fft = &RealFft2d::Get(rows, cols);
      t.otf = KernelSpectrum(k, rows, cols);
    }
  }
}

cv::Mat EffOperator::Apply(const cv::Mat& latent) const {
  Require(latent.type() == CV_32FC1 && latent.size() == latent_,
          "EFF operator: the latent must be CV_32FC1 of the padded frame's size");
  return Run(latent, Pass::kForward, {});
}

cv::Mat EffOperator::ApplyAdjoint(const cv::Mat& blurred) const {
  Require(blurred.type() == CV_32FC1 && blurred.size() == frame_,
          "EFF operator: the blurred image must be CV_32FC1 of the frame's size");
  return Run(blurred, Pass::kAdjoint, {});
}

cv::Mat EffOperator::ApplyInverse(const cv::Mat& residual, const EffInverseWeights& weights) const {
  Require(residual.type() == CV_32FC1 && residual.size() == latent_,
          "EFF operator: the residual must be CV_32FC1 of the padded frame's size");
  Require(weights.data > 0 && weights.gradient >= 0 && weights.curvature >= 0,
          "EFF operator: inverse weights must be positive");
  return Run(residual, Pass::kInverse, weights);
}

cv::Mat EffOperator::Run(const cv::Mat& in, Pass pass, const EffInverseWeights& weights) const {
  const int ntiles = static_cast<int>(tiles_.size());
  const cv::Rect frame_in_latent(pad_.width, pad_.height, frame_.width, frame_.height);
#pragma omp parallel for schedule(dynamic)
  for (int i = 0; i < ntiles; ++i) {
    const Tile& t = tiles_[i];
    const RealFft2d& fft = *t.fft;
    const int rows = fft.rows(), cols = fft.cols();
    const std::size_t n = fft.spectrum_size(), npix = static_cast<std::size_t>(rows) * cols;
    thread_local ComplexBuffer spectrum;
    spectrum.resize(n);
    RealBuffer& real = results_[i];
    real.assign(npix, 0.0f);
    const cv::Rect& s = t.support;
    if (pass == Pass::kAdjoint) {
      // The blurred data the support's correlation reads (zero outside the frame).
      const cv::Rect r = t.window & frame_in_latent;
      for (int y = r.y; y < r.y + r.height; ++y) {
        const float* src = in.ptr<float>(y - pad_.height) + (r.x - pad_.width);
        std::copy(
            src, src + r.width,
            real.data() + static_cast<std::size_t>(y - t.window.y) * cols + (r.x - t.window.x));
      }
    } else {
      const std::vector<float>& wx = pass == Pass::kForward ? t.wx : t.swx;
      const std::vector<float>& wy = pass == Pass::kForward ? t.wy : t.swy;
      for (int y = 0; y < s.height; ++y) {
        const float* src = in.ptr<float>(s.y + y) + s.x;
        float* dst = real.data() + static_cast<std::size_t>(s.y + y - t.window.y) * cols +
                     (s.x - t.window.x);
        for (int x = 0; x < s.width; ++x) dst[x] = wy[y] * wx[x] * src[x];
      }
    }
    fft.Forward(real.data(), spectrum.data());
    const float scale = 1.0f / static_cast<float>(npix);
    const Complex* K = t.otf.data();
    if (pass == Pass::kForward) {
      for (std::size_t j = 0; j < n; ++j) spectrum[j] *= K[j] * scale;
    } else if (pass == Pass::kAdjoint) {
      for (std::size_t j = 0; j < n; ++j) spectrum[j] *= std::conj(K[j]) * scale;
    } else {
      const PriorSpectra& prior = PriorSpectra::Get(rows, cols);
      const float a = static_cast<float>(weights.data), b = static_cast<float>(weights.gradient),
                  c = static_cast<float>(weights.curvature);
      for (std::size_t j = 0; j < n; ++j) {
        spectrum[j] *=
            scale / (a * std::norm(K[j]) + b * prior.gradient[j] + c * prior.curvature[j]);
      }
    }
    fft.Inverse(spectrum.data(), real.data());
  }
  // Deterministic blend: every output row sums its tiles in tile order, rows in parallel.
  const bool forward = pass == Pass::kForward;
  cv::Mat out(forward ? frame_ : latent_, CV_32F);  // each row zeroed by its thread below
  const cv::Point shift = forward ? cv::Point(pad_.width, pad_.height) : cv::Point(0, 0);
#pragma omp parallel for schedule(static)
  for (int y = 0; y < out.rows; ++y) {
    float* dst = out.ptr<float>(y);
    std::fill(dst, dst + out.cols, 0.0f);
    const int ly = y + shift.y;  // latent row
    for (int i = 0; i < ntiles; ++i) {
      const Tile& t = tiles_[i];
      auto row = [&] {
        return results_[i].data() + static_cast<std::size_t>(ly - t.window.y) * t.window.width;
      };
      if (forward) {
        const cv::Rect r = t.window & frame_in_latent;
        if (ly < r.y || ly >= r.y + r.height) continue;
        const float* src = row() + (r.x - t.window.x);
        float* o = dst + (r.x - shift.x);
        for (int x = 0; x < r.width; ++x) o[x] += src[x];
        continue;
      }
      const cv::Rect& s = t.support;
      if (ly < s.y || ly >= s.y + s.height) continue;
      const std::vector<float>& wx = pass == Pass::kAdjoint ? t.wx : t.swx;
      const float wy = (pass == Pass::kAdjoint ? t.wy : t.swy)[ly - s.y];
      const float* src = row() + (s.x - t.window.x);
      float* o = dst + s.x;
      for (int x = 0; x < s.width; ++x) o[x] += wy * wx[x] * src[x];
    }
  }
  return out;
}

}  // namespace unshake
