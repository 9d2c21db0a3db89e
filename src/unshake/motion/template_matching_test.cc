#include "unshake/motion/template_matching.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "unshake/testing/test_data.h"

namespace unshake {
namespace {

cv::Mat LoadGray(const std::filesystem::path& p) {
  cv::Mat g = cv::imread(p.string(), cv::IMREAD_GRAYSCALE), f;
  g.convertTo(f, CV_32F, 1.0 / 255);
  return f;
}

// A frame of `size` from `image` with content shifted by `d` (b(p) = image(p + origin - d)).
cv::Mat Shifted(const cv::Mat& image, cv::Point2d origin, Eigen::Vector2d d, cv::Size size) {
  cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, origin.x - d.x(), 0, 1, origin.y - d.y());
  cv::Mat out;
  cv::warpAffine(image, out, m, size, cv::INTER_CUBIC | cv::WARP_INVERSE_MAP, cv::BORDER_REFLECT);
  return out;
}

TEST(TemplateMatching, FindsSubpixelShiftsOfARealPhoto) {
  UNSHAKE_REQUIRE_DATA(path, "lai2016/sharp_text/text_02.png");
  const cv::Mat img = LoadGray(path);
  const cv::Size size(320, 240);
  for (const Eigen::Vector2d& d :
       {Eigen::Vector2d(17.3, 0), Eigen::Vector2d(-41.65, 2.4), Eigen::Vector2d(5.1, -3.8)}) {
    const cv::Mat a = Shifted(img, {100, 60}, {0, 0}, size), b = Shifted(img, {100, 60}, d, size);
    const PairDisplacement p = MatchFramePair(a, b);
    ASSERT_TRUE(p.valid()) << p.summary;
    // A tenth of a pixel: 1% of the 10 px a frame at 300 px/s and 30 fps moves.
    EXPECT_NEAR(p.displacement_px.x(), d.x(), 0.1) << p.summary;
    EXPECT_NEAR(p.displacement_px.y(), d.y(), 0.1) << p.summary;
  }
}

TEST(TemplateMatching, RejectsTexturelessFrames) {
  cv::Mat flat(240, 320, CV_32F, cv::Scalar(0.5));
  const PairDisplacement p = MatchFramePair(flat, flat);
  EXPECT_FALSE(p.valid());
  for (const auto& m : p.matches) EXPECT_EQ(m.reason, "low texture");
  EXPECT_THROW(EstimateSequenceVelocity({flat, flat}, 0.03), std::invalid_argument);
}

TEST(TemplateMatching, RejectsAmbiguousRepeatedTexture) {
  // Vertical stripes with a 10 px period: every 10 px is an equally good match.
  cv::Mat stripes(240, 320, CV_32F);
  for (int y = 0; y < 240; ++y)
    for (int x = 0; x < 320; ++x) stripes.at<float>(y, x) = 0.5f + 0.4f * std::sin(x * CV_PI / 5);
  const PairDisplacement p = MatchFramePair(stripes, stripes);
  EXPECT_FALSE(p.valid());
}

TEST(TemplateMatching, ConstantVelocityIgnoresABadPair) {
  UNSHAKE_REQUIRE_DATA(path, "lai2016/sharp_text/text_02.png");
  const cv::Mat img = LoadGray(path);
  const cv::Size size(320, 240);
  const Eigen::Vector2d u(12.25, 0.5);  // px per frame
  std::vector<cv::Mat> frames;
  for (int k = 0; k < 5; ++k) frames.push_back(Shifted(img, {150, 60}, k * u, size));
  frames[2] = cv::Mat(size, CV_32F, cv::Scalar(0.3));  // a dropped frame
  const VelocityEstimate v = EstimateSequenceVelocity(frames, 0.02);
  EXPECT_NEAR(v.velocity_px_s.x(), u.x() / 0.02, 0.01 * u.x() / 0.02) << v.summary;
  EXPECT_NEAR(v.velocity_px_s.y(), u.y() / 0.02, 2.0) << v.summary;
  EXPECT_THROW(EstimateSequenceVelocity({frames[0]}, 0.02), std::invalid_argument);
  EXPECT_THROW(EstimateSequenceVelocity(frames, 0), std::invalid_argument);
}

}  // namespace
}  // namespace unshake
