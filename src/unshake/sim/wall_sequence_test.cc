#include "unshake/sim/wall_sequence.h"

#include <gtest/gtest.h>

#include "unshake/image/convolve.h"
#include "unshake/image/image_io.h"
#include "unshake/image/metrics.h"
#include "unshake/motion/template_matching.h"
#include "unshake/testing/test_data.h"

namespace unshake {
namespace {

WallSequenceOptions Small(double speed_px_s, bool coded) {
  WallSequenceOptions o;
  o.frame_width = 256;
  o.frame_height = 192;
  o.frames = 4;
  o.frame_interval_s = 1.0 / 30;
  o.velocity_px_s = {speed_px_s, 0};
  o.shutter =
      coded ? ShutterTimeline::Coded(RaskarCode(), 1'000'000) : ShutterTimeline::Plain(26'000'000);
  return o;
}

// The sequences' blur is the kernel of the shutter timeline: convolving the sharp view
// with the exact kernel reproduces the blurred frame (up to noise and quantization).
TEST(WallSequence, BlurIsTheLinearKernel) {
  UNSHAKE_REQUIRE_DATA(path, "lai2016/sharp_text/text_02.png");
  const cv::Mat wall = ReadImage(path);
  WallSequenceOptions o = Small(900, true);
  o.frames = 2;
  o.noise_sigma = 0;
  o.quantize = false;
  // Frames wider than the blur, so the comparison has an interior.
  const WallSequence s = SimulateWallSequence(wall, o);
  ASSERT_EQ(s.blurred.size(), 2u);
  const cv::Mat predicted = ConvolveFft(s.sharp[1], s.kernel);
  const int r = s.kernel.cols / 2 + 2;
  EXPECT_GT(Psnr(s.blurred[1], predicted, r), 40) << "the blur is not the kernel's";
  // And it is a blur: far from the sharp view.
  EXPECT_LT(Psnr(s.blurred[1], s.sharp[1], r), 25);
}

TEST(WallSequence, VelocityWithinOnePercentFrom300To1500PxPerSecond) {
  for (const char* name : {"lai2016/sharp_text/text_02.png", "kodak24/kodim08.png"}) {
    UNSHAKE_REQUIRE_DATA(path, name);
    const cv::Mat wall = ReadImage(path);
    for (const bool coded : {false, true}) {
      for (const double speed : {300.0, 900.0, 1500.0}) {
        SCOPED_TRACE(std::string(name) + (coded ? " coded " : " plain ") + std::to_string(speed));
        WallSequenceOptions o = Small(speed, coded);
        o.seed = static_cast<uint64_t>(speed) + coded;
        const WallSequence s = SimulateWallSequence(wall, o);
        const VelocityEstimate v = EstimateSequenceVelocity(s.blurred, o.frame_interval_s);
        EXPECT_NEAR(v.velocity_px_s.x(), speed, 0.01 * speed) << v.summary;
        EXPECT_NEAR(v.velocity_px_s.y(), 0, 0.01 * speed) << v.summary;
      }
    }
  }
}

TEST(WallSequence, DiagonalMotionAndLeftwardMotion) {
  UNSHAKE_REQUIRE_DATA(path, "lai2016/sharp_text/text_02.png");
  const cv::Mat wall = ReadImage(path);
  for (const Eigen::Vector2d& v : {Eigen::Vector2d(-700, 0), Eigen::Vector2d(600, 150)}) {
    WallSequenceOptions o = Small(0, false);
    o.velocity_px_s = v;
    const WallSequence s = SimulateWallSequence(wall, o);
    const VelocityEstimate e = EstimateSequenceVelocity(s.blurred, o.frame_interval_s);
    EXPECT_NEAR(e.velocity_px_s.x(), v.x(), 0.01 * v.norm()) << e.summary;
    EXPECT_NEAR(e.velocity_px_s.y(), v.y(), 0.01 * v.norm()) << e.summary;
  }
}

TEST(WallSequence, IsSeededAndRefusesWallsTooSmall) {
  UNSHAKE_REQUIRE_DATA(path, "lai2016/sharp_text/text_02.png");
  const cv::Mat wall = ReadImage(path);
  WallSequenceOptions o = Small(900, false);
  o.frames = 2;
  const WallSequence a = SimulateWallSequence(wall, o), b = SimulateWallSequence(wall, o);
  EXPECT_EQ(cv::norm(a.blurred[1], b.blurred[1], cv::NORM_INF), 0);
  o.seed = 99;
  EXPECT_GT(cv::norm(a.blurred[1], SimulateWallSequence(wall, o).blurred[1], cv::NORM_INF), 0);
  o.frames = 40;
  EXPECT_THROW(SimulateWallSequence(wall, o), std::invalid_argument);
}

}  // namespace
}  // namespace unshake
