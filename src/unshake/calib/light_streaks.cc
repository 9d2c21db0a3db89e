#include "unshake/calib/light_streaks.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "unshake/util/errors.h"

namespace unshake {

void LightStreakOptions::Validate() const {
  Require(saturation > 0 && saturation <= 1, "light streaks: saturation must be in (0, 1]");
  Require(extent_level > 0 && extent_level <= saturation,
          "light streaks: extent_level must be in (0, saturation]");
  Require(min_saturated_px >= 1 && max_saturated_px >= min_saturated_px,
          "light streaks: need 1 <= min_saturated_px <= max_saturated_px");
  Require(min_saturated_fraction >= 0 && min_saturated_fraction <= 1,
          "light streaks: min_saturated_fraction must be in [0, 1]");
  Require(max_extent_px >= 0, "light streaks: max_extent_px must not be negative");
  Require(max_half_width_px > 0, "light streaks: max_half_width_px must be positive");
  Require(margin_px >= 2, "light streaks: margin_px must be at least 2");
  Require(max_surround > 0 && max_surround < saturation,
          "light streaks: max_surround must be in (0, saturation)");
  Require(max_streaks >= 1, "light streaks: max_streaks must be at least 1");
}

void StreakMatchOptions::Validate() const {
  Require(light_sigma_px >= 0 && shape_sigma_px >= 0, "streak match: sigmas must not be negative");
  Require(robust_scale > 0, "streak match: robust_scale must be positive");
  Require(agree_above > 0 && agree_above <= 1, "streak match: agree_above must be in (0, 1]");
}

namespace {

cv::Mat Brightest(const cv::Mat& image) {
  if (image.channels() == 1) return image;
  std::vector<cv::Mat> c;
  cv::split(image, c);
  cv::Mat m = cv::max(c[0], c[1]);
  return cv::max(m, c[2]);
}

cv::Mat Smoothed(const cv::Mat& m, double sigma) {
  if (sigma <= 0) return m.clone();
  cv::Mat out;
  cv::GaussianBlur(m, out, cv::Size(0, 0), sigma, sigma, cv::BORDER_CONSTANT);
  return out;
}

// Zero border wide enough for a Gaussian of `sigma` to spread into.
cv::Mat Padded(const cv::Mat& m, double sigma) {
  const int pad = static_cast<int>(std::ceil(3 * sigma)) + 1;
  cv::Mat out;
  cv::copyMakeBorder(m, out, pad, pad, pad, pad, cv::BORDER_CONSTANT, 0);
  return out;
}

// The cosine similarity of two non-negative shapes at their best relative shift (every shift at
// which they overlap; the peak refined by a parabola in x and in y).
double BestShiftCosine(const cv::Mat& fixed, const cv::Mat& moving) {
  const double norm = std::sqrt(cv::sum(fixed.mul(fixed))[0] * cv::sum(moving.mul(moving))[0]);
  if (norm <= 0) return 0;
  cv::Mat padded;
  cv::copyMakeBorder(fixed, padded, moving.rows - 1, moving.rows - 1, moving.cols - 1,
                     moving.cols - 1, cv::BORDER_CONSTANT, 0);
  cv::Mat corr;
  cv::matchTemplate(padded, moving, corr, cv::TM_CCORR);
  double peak;
  cv::Point at;
  cv::minMaxLoc(corr, nullptr, &peak, nullptr, &at);
  // Sub-pixel: the parabolas' vertex heights (separable approximation).
  auto excess = [](double a, double b, double c) {
    const double curvature = a - 2 * b + c;
    if (curvature >= 0) return 0.0;
    const double t = std::clamp(0.5 * (a - c) / curvature, -0.5, 0.5);
    return 0.5 * (c - a) * t + 0.5 * curvature * t * t;
  };
  double refined = peak;
  if (at.x > 0 && at.x + 1 < corr.cols) {
    refined += excess(corr.at<float>(at.y, at.x - 1), peak, corr.at<float>(at.y, at.x + 1));
  }
  if (at.y > 0 && at.y + 1 < corr.rows) {
    refined += excess(corr.at<float>(at.y - 1, at.x), peak, corr.at<float>(at.y + 1, at.x));
  }
  return std::clamp(refined / norm, 0.0, 1.0);
}

// The streak a point light makes through `kernel` when bright enough to saturate
// `saturated_px` pixels: min(1, F·(kernel ⊛ light)), F set by that count.
cv::Mat ClippedKernelShape(const cv::Mat& kernel, int saturated_px, double light_sigma) {
  cv::Mat nonzero = kernel > 0;
  const cv::Rect support = cv::boundingRect(nonzero);
  if (support.area() == 0) return cv::Mat();
  cv::Mat k = Smoothed(Padded(kernel(support), light_sigma), light_sigma);
  std::vector<float> values;
  values.reserve(k.total());
  for (int y = 0; y < k.rows; ++y) {
    const float* row = k.ptr<float>(y);
    for (int x = 0; x < k.cols; ++x) {
      if (row[x] > 0) values.push_back(row[x]);
    }
  }
  if (values.empty()) return cv::Mat();
  const std::size_t rank = std::min<std::size_t>(values.size(), std::max(1, saturated_px)) - 1;
  std::nth_element(values.begin(), values.begin() + rank, values.end(), std::greater<float>());
  const double level = values[rank];
  cv::Mat shape;
  cv::min(k / level, 1.0, shape);
  return shape;
}

}  // namespace

std::vector<LightStreak> DetectLightStreaks(const cv::Mat& blurred,
                                            const LightStreakOptions& options) {
  options.Validate();
  Require(blurred.type() == CV_32FC1 || blurred.type() == CV_32FC3,
          "light streaks need a linear CV_32FC1 or CV_32FC3 photo");
  const cv::Mat bright = Brightest(blurred);
  const cv::Mat saturated = bright >= options.saturation;
  std::vector<LightStreak> streaks;
  if (cv::countNonZero(saturated) == 0) return streaks;
  // A streak is a region brighter than `extent_level` that holds saturated pixels (hysteresis):
  // where the motion was fast its brightness dips below saturation, and the dimmer parts join
  // the pieces (dilated by 1 px so that a dip to the noise floor over a pixel or two does too).
  cv::Mat grouped;
  cv::dilate(bright >= options.extent_level, grouped,
             cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)));
  cv::Mat labels, stats, centroids;
  const int groups = cv::connectedComponentsWithStats(grouped, labels, stats, centroids, 8, CV_32S);
  const int width = blurred.cols, height = blurred.rows;
  const int max_extent =
      options.max_extent_px > 0 ? options.max_extent_px : std::max(8, std::min(width, height) / 4);
  const cv::Rect frame(0, 0, width, height);
  for (int i = 1; i < groups; ++i) {
    const cv::Rect box(stats.at<int>(i, cv::CC_STAT_LEFT), stats.at<int>(i, cv::CC_STAT_TOP),
                       stats.at<int>(i, cv::CC_STAT_WIDTH), stats.at<int>(i, cv::CC_STAT_HEIGHT));
    const int count = cv::countNonZero((labels(box) == i) & saturated(box));
    if (count < options.min_saturated_px || count > options.max_saturated_px) continue;
    const int extent = std::max(box.width, box.height);
    if (extent > max_extent) continue;
    // A streak cut by the frame is not the whole kernel.
    if (box.x < 2 || box.y < 2 || box.br().x > width - 2 || box.br().y > height - 2) continue;
    const int m = options.margin_px;
    const cv::Rect rect =
        cv::Rect(box.x - m, box.y - m, box.width + 2 * m, box.height + 2 * m) & frame;
    const cv::Mat region = labels(rect) == i;
    const cv::Mat own = region & saturated(rect);
    if (cv::countNonZero(saturated(rect) & ~own) > 0) continue;  // another light too close
    // Thin: where the path folds the saturated band widens, so the bound grows with the extent.
    cv::Mat inside;
    cv::distanceTransform(own, inside, cv::DIST_L2, 3);
    double half_width;
    cv::minMaxLoc(inside, nullptr, &half_width);
    if (half_width > std::max(options.max_half_width_px, 0.15 * extent)) continue;
    // A few saturated pixels in a large bright area (a lit wall, a highlight's surroundings):
    // the region must be thin too, and mostly saturated near its core.
    const int region_px = cv::countNonZero(region);
    if (count < options.min_saturated_fraction * region_px) continue;
    cv::Mat region_inside;
    cv::distanceTransform(region, region_inside, cv::DIST_L2, 3);
    double region_half_width;
    cv::minMaxLoc(region_inside, nullptr, &region_half_width);
    if (region_half_width > std::max(options.max_half_width_px + 2, 0.15 * extent)) continue;
    // The surroundings: farther than 4 px from the streak's region.
    cv::Mat outside;
    cv::distanceTransform(~region, outside, cv::DIST_L2, 3);
    const cv::Mat around = outside > 4.0f;
    std::vector<float> level;
    const cv::Mat b = bright(rect);
    for (int y = 0; y < rect.height; ++y) {
      for (int x = 0; x < rect.width; ++x) {
        if (around.at<uint8_t>(y, x)) level.push_back(b.at<float>(y, x));
      }
    }
    if (level.size() < 16) continue;
    std::sort(level.begin(), level.end());
    const double p90 = level[static_cast<std::size_t>(0.9 * (level.size() - 1))];
    if (p90 >= options.max_surround) continue;
    const double background = level[level.size() / 2];
    LightStreak s;
    s.box = box;
    s.patch_rect = rect;
    s.saturated_px = count;
    s.isolation = 1 - p90 / options.max_surround;
    cv::Mat patch = b - background;
    cv::max(patch, 0.0, patch);
    cv::min(patch, 1.0, patch);
    s.patch = patch;
    // The centroid of the clipped light over its region.
    cv::Mat weight = cv::Mat::zeros(patch.size(), CV_32F);
    patch.copyTo(weight, region);
    const cv::Moments mo = cv::moments(weight, false);
    s.centre = Eigen::Vector2d(rect.x + mo.m10 / mo.m00, rect.y + mo.m01 / mo.m00);
    streaks.push_back(std::move(s));
  }
  std::stable_sort(streaks.begin(), streaks.end(), [](const LightStreak& a, const LightStreak& b) {
    return a.isolation > b.isolation;
  });
  if (static_cast<int>(streaks.size()) > options.max_streaks) streaks.resize(options.max_streaks);
  // Agreement: one motion blurs every light alike (up to the field's slow change and the
  // lights' brightness), so a streak unlike all others is more likely a lit shape.
  const StreakMatchOptions match;
  std::vector<cv::Mat> shapes;
  for (const LightStreak& s : streaks) {
    shapes.push_back(Smoothed(Padded(s.patch, match.shape_sigma_px), match.shape_sigma_px));
  }
  for (std::size_t i = 0; i < streaks.size(); ++i) {
    for (std::size_t j = i + 1; j < streaks.size(); ++j) {
      const double c = BestShiftCosine(shapes[i], shapes[j]);
      streaks[i].agreement = std::max(streaks[i].agreement, c);
      streaks[j].agreement = std::max(streaks[j].agreement, c);
    }
  }
  if (streaks.size() == 1) streaks[0].agreement = 0.5;  // nothing to compare with
  return streaks;
}

double LightStreakConfidence(const std::vector<LightStreak>& streaks) {
  if (streaks.empty()) return 0;
  double quality = 0;
  for (const LightStreak& s : streaks) quality += s.isolation * s.agreement / streaks.size();
  // Three good streaks give ~0.6 of the full weight, eight ~0.93.
  return (1 - std::exp(-static_cast<double>(streaks.size()) / 3)) * quality;
}

double StreakKernelSimilarity(const LightStreak& streak, const cv::Mat& kernel,
                              const StreakMatchOptions& options) {
  options.Validate();
  Require(kernel.type() == CV_32FC1 && !kernel.empty(), "streak match needs a CV_32FC1 kernel");
  const cv::Mat shape = ClippedKernelShape(kernel, streak.saturated_px, options.light_sigma_px);
  if (shape.empty()) return 0;
  const double s = options.shape_sigma_px;
  return BestShiftCosine(Smoothed(Padded(streak.patch, s), s), Smoothed(Padded(shape, s), s));
}

LightStreakScore ScoreLightStreaks(const std::vector<LightStreak>& streaks,
                                   const KernelAt& kernel_at, const StreakMatchOptions& options) {
  options.Validate();
  LightStreakScore score;
  if (streaks.empty()) return score;
  score.similarity.resize(streaks.size());
  for (std::size_t i = 0; i < streaks.size(); ++i) {
    score.similarity[i] = StreakKernelSimilarity(streaks[i], kernel_at(streaks[i].centre), options);
  }
  double cost = 0, mean = 0, agree = 0;
  const double c2 = options.robust_scale * options.robust_scale;
  for (double v : score.similarity) {
    const double e = 1 - v;
    cost += e * e / (e * e + c2);
    mean += v;
    agree += v >= options.agree_above;
  }
  const double n = static_cast<double>(streaks.size());
  score.cost = cost / n;
  score.mean_similarity = mean / n;
  score.agreement = agree / n;
  return score;
}

}  // namespace unshake
