#include "unshake/restore/linear_sparse.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>

#include "unshake/image/convolve.h"
#include "unshake/kernel/flutter_code.h"
#include "unshake/kernel/linear_kernel.h"
#include "unshake/restore/linear_blur.h"

namespace unshake {
namespace {

// The robot's coded blur (docs/robot.md): Raskar's code at 1 ms chops, 900 px/s: 46.8 px.
constexpr double kCodeLengthPx = 46.8;

struct Strokes {
  cv::Mat sharp, blurred;  // canvas-sized, linear
  std::vector<cv::Point> centres;
};

// Dark vertical strokes ("letters", 3 px wide, 12 px tall) on flat grey, 150 px apart so that
// each stroke's echoes at ±46.8 px fall on flat grey; blurred by the code with seeded noise.
Strokes MakeStrokes(const LinearDeblurrer& deblurrer, const cv::Mat& kernel) {
  Strokes s;
  const cv::Size cs = deblurrer.canvas_size();
  const cv::Rect fr = deblurrer.frame_rect();
  s.sharp = cv::Mat(cs, CV_32F, cv::Scalar(0.6));
  for (int x = fr.x + 75; x + 75 <= fr.x + fr.width; x += 150) {
    for (int y = fr.y + 14; y + 26 <= fr.y + fr.height; y += 30) {
      s.sharp(cv::Rect(x - 1, y, 3, 12)).setTo(0.05);
      s.centres.push_back({x, y + 6});
    }
  }
  s.blurred = ConvolveDirect(s.sharp, kernel);
  cv::Mat noise(cs, CV_32F);
  cv::RNG rng(7);
  rng.fill(noise, cv::RNG::NORMAL, 0, 0.002);
  s.blurred += noise;
  return s;
}

// The largest mean |error| over a stroke's rows at the offsets ±(code length ± 4 px) from
// its centre, averaged over the strokes, in units of the strokes' contrast (0.55).
double EchoLevel(const cv::Mat& latent, const Strokes& s, const cv::Rect& frame) {
  const cv::Mat error = latent - s.sharp(frame);
  double total = 0;
  for (const cv::Point& c : s.centres) {
    double worst = 0;
    for (int side : {-1, 1}) {
      for (int d = static_cast<int>(kCodeLengthPx) - 4; d <= static_cast<int>(kCodeLengthPx) + 4;
           ++d) {
        double sum = 0;
        for (int y = c.y - 6; y < c.y + 6; ++y) {
          sum += std::abs(error.at<float>(y - frame.y, c.x + side * d - frame.x));
        }
        worst = std::max(worst, sum / 12);
      }
    }
    total += worst;
  }
  return total / s.centres.size() / 0.55;
}

// Mean |error| within ±3 px of the strokes' centres, in units of their contrast.
double StrokeError(const cv::Mat& latent, const Strokes& s, const cv::Rect& frame) {
  const cv::Mat error = latent - s.sharp(frame);
  double sum = 0;
  for (const cv::Point& c : s.centres) {
    for (int y = c.y - 6; y < c.y + 6; ++y) {
      for (int d = -3; d <= 3; ++d)
        sum += std::abs(error.at<float>(y - frame.y, c.x + d - frame.x));
    }
  }
  return sum / (12 * 7 * s.centres.size()) / 0.55;
}

// The Gaussian prior leaves faint copies of the strokes about a code-length beside them; the
// sparse refinement removes them (the canvas around the frame observed, as neighbours fill it).
TEST(LinearSparse, RemovesTheCodesEchoesBesideStrokes) {
  const cv::Mat kernel = LinearKernel({900, 0}, ShutterTimeline::Coded(RaskarCode(), 1'000'000));
  LinearDeblurOptions gauss;
  gauss.noise_sigma = 0.002;
  gauss.iterations = 80;  // as `unshake sequence` runs it
  LinearDeblurOptions sparse = gauss;
  sparse.sparse_steps = 6;
  const cv::Size frame(480, 96);
  const LinearDeblurrer g(frame, kernel, gauss), h(frame, kernel, sparse);
  const Strokes s = MakeStrokes(g, kernel);
  cv::Mat observed(g.canvas_size(), CV_8U, cv::Scalar(255));
  const double echo_gauss =
      EchoLevel(g.DeblurCanvas(s.blurred, observed).latent, s, g.frame_rect());
  const double echo_sparse =
      EchoLevel(h.DeblurCanvas(s.blurred, observed).latent, s, h.frame_rect());
  // Measured: 0.0224 (Gaussian prior) and 0.0075 (total variation, the default).
  EXPECT_LT(echo_sparse, 0.011);
  EXPECT_LT(echo_sparse, echo_gauss / 2);
  // The strokes themselves come back too (measured 0.141 and 0.044).
  EXPECT_LT(StrokeError(h.DeblurCanvas(s.blurred, observed).latent, s, h.frame_rect()), 0.065);
}

// With nothing observed around the frame (reflected surroundings) the refill keeps the
// borders from ringing: RMS error over the whole frame, measured 0.0129 (Gaussian) and 0.0046.
TEST(LinearSparse, ReflectedBordersStayClean) {
  const cv::Mat kernel = LinearKernel({900, 0}, ShutterTimeline::Coded(RaskarCode(), 1'000'000));
  LinearDeblurOptions options;
  options.noise_sigma = 0.002;
  options.iterations = 80;
  const cv::Size frame(480, 96);
  const LinearDeblurrer g(frame, kernel, options);
  options.sparse_steps = 6;
  const LinearDeblurrer h(frame, kernel, options);
  const Strokes s = MakeStrokes(g, kernel);
  auto rms = [&](const LinearDeblurrer& d) {
    const cv::Mat e = d.Deblur(s.blurred(d.frame_rect())).latent - s.sharp(d.frame_rect());
    return std::sqrt(cv::mean(e.mul(e))[0]);
  };
  const double gauss = rms(g), sparse = rms(h);
  EXPECT_LT(sparse, 0.0069);
  EXPECT_LT(sparse, gauss / 2);
}

TEST(LinearSparse, RejectsBadOptions) {
  LinearDeblurOptions o;
  o.sparse_alpha = 0;
  EXPECT_THROW(o.Validate(), std::invalid_argument);
  o.sparse_alpha = 2.0 / 3.0;
  o.sparse_steps = 21;
  EXPECT_THROW(o.Validate(), std::invalid_argument);
  o.sparse_steps = 6;
  o.sparse_iterations = 0;
  EXPECT_THROW(o.Validate(), std::invalid_argument);
}

}  // namespace
}  // namespace unshake
