#include "unshake/guard/ghost_check.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "unshake/guard/guard.h"
#include "unshake/restore/noise.h"
#include "unshake/util/errors.h"

namespace unshake {

void GhostCheckOptions::Validate() const {
  Require(limit > 0 && limit <= 2, "guard: the ghost limit must be in (0, 2]");
  Require(min_contrast >= 0 && min_contrast < 1e3, "guard: the ghost contrast must be in [0, 1e3)");
}

namespace {

constexpr double kShortestLinePx = 4;  // shorter ghosts sit on the edges themselves
constexpr double kWorkingSizePx = 1024;

// The derivative of `grey` along the unit vector `axis`.
cv::Mat DerivativeAlong(const cv::Mat& grey, const cv::Point2d& axis) {
  cv::Mat gx, gy;
  cv::Sobel(grey, gx, CV_32F, 1, 0, 3);
  cv::Sobel(grey, gy, CV_32F, 0, 1, 3);
  return axis.x * gx + axis.y * gy;
}

// The first corners of half-overlapping regions of `size` over `extent`, the last flush with
// its end.
std::vector<int> RegionStarts(int extent, int size) {
  std::vector<int> starts;
  for (int s = 0; s + size <= extent; s += size / 2) starts.push_back(s);
  if (starts.empty() || starts.back() + size < extent) starts.push_back(extent - size);
  return starts;
}

cv::Mat WorkingGrey(const cv::Mat& image, double scale) {
  cv::Mat grey, work;
  if (image.channels() == 3)
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  else
    grey = image;
  cv::resize(grey, work, cv::Size(), scale, scale, cv::INTER_AREA);
  return work;
}

// The longest KernelBlurPx over at most 8×8 of the field's tiles, evenly spread: only the
// regions' size follows from it, and every kernel of a fine field costs 0.2 s at 2 MP.
double SampledBlurPx(const KernelField& field) {
  const int step_x = std::max(1, field.tiles_x() / 8), step_y = std::max(1, field.tiles_y() / 8);
  double blur = 0;
  for (int ty = step_y / 2; ty < field.tiles_y(); ty += step_y)
    for (int tx = step_x / 2; tx < field.tiles_x(); tx += step_x)
      blur = std::max(blur, KernelBlurPx(field.kernel(tx, ty)));
  return blur;
}

// The kernel line (full-resolution px) of the field's tile that holds point (x, y).
cv::Point2d FieldLineAt(const KernelField& field, double x, double y) {
  const int tx =
      std::clamp(static_cast<int>(x * field.tiles_x() / field.width()), 0, field.tiles_x() - 1);
  const int ty =
      std::clamp(static_cast<int>(y * field.tiles_y() / field.height()), 0, field.tiles_y() - 1);
  return KernelLinePx(field.kernel(tx, ty));
}

// Where regions keep the input: 0 there, 1 elsewhere, smoothed over an eighth of a region so
// that no seam shows, at the photo's size. Drawn on cells of a sixteenth of a region (the
// smoothing makes finer pointless) and scaled up: a full-size blur of that width cost 0.3 s
// at 2 MP.
cv::Mat DeblurredWeight(const std::vector<GhostRegion>& regions, cv::Size photo,
                        int region_photo_px) {
  const double cell = std::max(1.0, region_photo_px / 16.0);
  const cv::Size cells(static_cast<int>(std::ceil(photo.width / cell)),
                       static_cast<int>(std::ceil(photo.height / cell)));
  cv::Mat weight(cells, CV_32F, cv::Scalar(1));
  for (const GhostRegion& r : regions) {
    if (!r.keeps_input) continue;
    const cv::Rect c(cvRound(r.rect.x / cell), cvRound(r.rect.y / cell),
                     cvRound(r.rect.width / cell), cvRound(r.rect.height / cell));
    weight(c & cv::Rect(cv::Point(), cells)).setTo(0);
  }
  cv::GaussianBlur(weight, weight, cv::Size(), 2.0, 0, cv::BORDER_REPLICATE);
  cv::Mat full;
  cv::resize(weight, full, photo, 0, 0, cv::INTER_LINEAR);
  return full;
}

// The largest normalized correlation of the derivative `d` with itself displaced by 0.85–1.15
// × `line`.
double LagCorrelation(const cv::Mat& d, const cv::Point2d& line) {
  double best = -1;
  for (double s = 0.85; s <= 1.15 + 1e-9; s += 0.05) {
    const int dx = cvRound(line.x * s), dy = cvRound(line.y * s);
    const cv::Rect a(std::max(0, -dx), std::max(0, -dy), d.cols - std::abs(dx),
                     d.rows - std::abs(dy));
    if (a.width < 8 || a.height < 8) continue;
    const cv::Mat p = d(a), q = d(a + cv::Point(dx, dy));
    best = std::max(best, p.dot(q) / std::sqrt(p.dot(p) * q.dot(q) + 1e-30));
  }
  return best;
}

// The RMS of the derivative `d` over that of white noise of σ `noise` (a Sobel derivative of
// white noise has σ·sqrt(12)).
double ContrastOverNoise(const cv::Mat& d, double noise) {
  return std::sqrt(d.dot(d) / d.total()) / (std::sqrt(12.0) * std::max(noise, 1e-6));
}

}  // namespace

double Excess(const GhostRegion& region) {
  return region.output_correlation - std::max(0.0, region.input_correlation);
}

double GhostCorrelation(const cv::Mat& grey, const cv::Point2d& line) {
  const double length = std::hypot(line.x, line.y);
  if (length < kShortestLinePx) return 0;
  return LagCorrelation(DerivativeAlong(grey, line / length), line);
}

GhostCheck CheckGhosts(const cv::Mat& blurred, const cv::Mat& latent, const KernelField& field,
                       const GhostCheckOptions& options) {
  options.Validate();
  Require(blurred.size() == latent.size() && blurred.type() == latent.type(),
          "ghost check: the input and the output differ in size or type");
  GhostCheck check;
  if (!options.enabled) return check;
  const double scale = std::min(1.0, kWorkingSizePx / std::max(blurred.cols, blurred.rows));
  const double blur_px = SampledBlurPx(field) * scale;
  const cv::Mat in = WorkingGrey(blurred, scale), out = WorkingGrey(latent, scale);
  // Regions 2.5 kernel lengths wide, so that a ghost lies inside its edge's region.
  const int region_px = std::min(
      {256, std::max(128, 2 * static_cast<int>(std::ceil(1.25 * blur_px))), in.cols, in.rows});
  if (blur_px < kShortestLinePx || region_px < 32) return check;
  for (int y : RegionStarts(in.rows, region_px)) {
    for (int x : RegionStarts(in.cols, region_px)) {
      GhostRegion r;
      r.rect = cv::Rect(cvRound(x / scale), cvRound(y / scale), cvRound(region_px / scale),
                        cvRound(region_px / scale)) &
               cv::Rect(0, 0, blurred.cols, blurred.rows);
      check.regions.push_back(r);
    }
  }
  const double noise = EstimateNoiseSigma(in);
  const int count = static_cast<int>(check.regions.size());
#pragma omp parallel for schedule(dynamic)
  for (int i = 0; i < count; ++i) {
    GhostRegion& r = check.regions[i];
    const cv::Point2d line =
        FieldLineAt(field, r.rect.x + r.rect.width / 2.0, r.rect.y + r.rect.height / 2.0) * scale;
    const cv::Rect w(cvRound(r.rect.x * scale), cvRound(r.rect.y * scale), region_px, region_px);
    const cv::Rect inside = w & cv::Rect(cv::Point(), in.size());
    const double length = std::hypot(line.x, line.y);
    if (length < kShortestLinePx) continue;  // this region's kernel is too short for ghosts
    const cv::Mat d_in = DerivativeAlong(in(inside), line / length);
    const cv::Mat d_out = DerivativeAlong(out(inside), line / length);
    r.input_correlation = LagCorrelation(d_in, line);
    r.output_correlation = LagCorrelation(d_out, line);
    r.input_contrast = ContrastOverNoise(d_in, noise);
    r.output_contrast = ContrastOverNoise(d_out, noise);
    r.keeps_input = r.output_contrast >= options.min_contrast && Excess(r) > options.limit;
  }
  for (const GhostRegion& r : check.regions) check.regions_kept += r.keeps_input;
  check.measured = true;
  if (check.regions_kept > 0)
    check.deblurred_weight =
        DeblurredWeight(check.regions, blurred.size(), cvRound(region_px / scale));
  return check;
}

void BlendWithInput(const cv::Mat& blurred, const cv::Mat& weight, cv::Mat& latent) {
  Require(weight.size() == blurred.size() && weight.type() == CV_32F &&
              latent.size() == blurred.size() && latent.type() == blurred.type() &&
              blurred.depth() == CV_32F,
          "ghost check: the weights, the input and the output differ in size or type");
  const int channels = blurred.channels();
  // In place, row by row: a photo near the memory limit has no room for temporaries.
#pragma omp parallel for schedule(static)
  for (int y = 0; y < blurred.rows; ++y) {
    const float* w = weight.ptr<float>(y);
    const float* in = blurred.ptr<float>(y);
    float* out = latent.ptr<float>(y);
    for (int x = 0; x < blurred.cols; ++x) {
      for (int c = 0; c < channels; ++c) {
        const int i = x * channels + c;
        out[i] = w[x] * out[i] + (1 - w[x]) * in[i];
      }
    }
  }
}

nlohmann::json DescribeGhostCheck(const GhostCheck& check, const GhostCheckOptions& options) {
  if (!check.measured) return {{"measured", false}};
  double largest = -2;
  nlohmann::json kept = nlohmann::json::array();
  for (const GhostRegion& r : check.regions) {
    largest = std::max(largest, Excess(r));
    if (r.keeps_input)
      kept.push_back({{"rect", {r.rect.x, r.rect.y, r.rect.width, r.rect.height}},
                      {"input_correlation", r.input_correlation},
                      {"output_correlation", r.output_correlation},
                      {"input_contrast", r.input_contrast},
                      {"output_contrast", r.output_contrast}});
  }
  return {{"measured", true},
          {"limit", options.limit},
          {"regions", check.regions.size()},
          {"regions_kept", check.regions_kept},
          {"largest_excess", largest},
          {"kept", kept}};
}

}  // namespace unshake
