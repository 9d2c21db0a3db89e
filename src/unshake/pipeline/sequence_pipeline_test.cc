#include "unshake/pipeline/sequence_pipeline.h"

#include <gtest/gtest.h>

#include "unshake/image/color.h"
#include "unshake/image/image_io.h"
#include "unshake/image/metrics.h"
#include "unshake/sim/wall_sequence.h"
#include "unshake/testing/test_data.h"

namespace unshake {
namespace {

// PSNR of the 8-bit sRGB files the tool would write, over `border`-trimmed interiors.
double FilePsnr(const cv::Mat& reference, const cv::Mat& image, int border = 0) {
  cv::Mat a, b;
  EncodeForWriting(reference, {}).convertTo(a, CV_32F, 1.0 / 255);
  EncodeForWriting(image, {}).convertTo(b, CV_32F, 1.0 / 255);
  return Psnr(a, b, border);
}

struct Scores {
  double blurred = 0, deblurred = 0, deblurred_interior = 0;
};

Scores RunSequence(const cv::Mat& wall, const WallSequenceOptions& sim, SequenceOptions options,
                   SequenceResult* out = nullptr) {
  const WallSequence seq = SimulateWallSequence(wall, sim);
  options.frame_interval_s = sim.frame_interval_s;
  options.shutter = sim.shutter;
  SequenceResult r = DeblurSequence(seq.blurred, options);
  Scores s;
  const int n = static_cast<int>(seq.sharp.size());
  // The interior: more than the blur's reach from the frame edges.
  const int reach = static_cast<int>(std::ceil(r.blur_length_px / 2)) + 2;
  for (int k = 0; k < n; ++k) {
    s.blurred += FilePsnr(seq.sharp[k], seq.blurred[k]) / n;
    s.deblurred += FilePsnr(seq.sharp[k], r.deblurred[k]) / n;
    s.deblurred_interior += FilePsnr(seq.sharp[k], r.deblurred[k], reach) / n;
  }
  if (out) *out = std::move(r);
  return s;
}

WallSequenceOptions TextWall(bool coded) {
  WallSequenceOptions o;
  o.frame_width = 320;
  o.frame_height = 240;
  o.wall_scale = 1.5;  // letters of a poster seen from a metre or so
  o.frames = 5;
  o.frame_interval_s = 1.0 / 60;
  o.velocity_px_s = {900, 0};
  o.noise_sigma = 0.002;
  o.shutter = coded ? ShutterTimeline::Coded(RaskarCode(), 1'000'000)
                    : ShutterTimeline::Plain(26'000'000);  // the same 26 ms open
  return o;
}

TEST(SequencePipeline, CodedExposureDeblursBetterThanPlainAtEqualOpenTime) {
  UNSHAKE_REQUIRE_DATA(path, "lai2016/sharp_text/text_02.png");
  const cv::Mat wall = ReadImage(path);
  SequenceOptions options;
  options.deblur.iterations = 80;
  SequenceResult coded_result;
  const Scores coded = RunSequence(wall, TextWall(true), options, &coded_result);
  const Scores plain = RunSequence(wall, TextWall(false), options);
  EXPECT_NEAR(coded_result.velocity.velocity_px_s.x(), 900, 9);
  EXPECT_NEAR(coded_result.blur_length_px, 46.8, 0.5);
  // Measured: plain 18.75 -> 22.31 dB (+3.56; interior 23.33), coded 18.11 -> 24.58 dB (+6.47;
  // interior 27.63); asserted about 0.5 dB below.
  EXPECT_GE(plain.deblurred, plain.blurred + 3.0);
  EXPECT_GE(coded.deblurred, coded.blurred + 6.0);
  EXPECT_GE(coded.deblurred_interior, plain.deblurred_interior + 3.8);
  EXPECT_GE(coded.deblurred, plain.deblurred + 1.8);
  // The report says what was found.
  EXPECT_EQ(coded_result.report["frames"], 5);
  EXPECT_TRUE(coded_result.report["shutter"]["coded"].get<bool>());
}

TEST(SequencePipeline, NeighbouringFramesFillTheBorders) {
  UNSHAKE_REQUIRE_DATA(path, "lai2016/sharp_text/text_02.png");
  const cv::Mat wall = ReadImage(path);
  SequenceOptions with, without;
  with.deblur.iterations = without.deblur.iterations = 80;
  without.border_neighbours = 0;
  const Scores a = RunSequence(wall, TextWall(true), with),
               b = RunSequence(wall, TextWall(true), without);
  // Measured: 24.58 dB with the neighbours, 21.51 without (+3.07); 0.5 dB to spare.
  EXPECT_GT(a.deblurred, b.deblurred + 2.5);
}

// The search finds the slant. (The deblurred slanted frames are not good yet: about 14 dB
// against 21 dB blurred here, see docs/robot.md, "What is left"; so no quality bound.)
TEST(SequencePipeline, AutoYawFindsTheSlantOfTheWall) {
  UNSHAKE_REQUIRE_DATA(path, "lai2016/sharp_text/text_02.png");
  const cv::Mat wall = ReadImage(path);
  WallSequenceOptions sim = TextWall(true);
  sim.frames = 3;
  sim.frame_width = 256;
  sim.frame_height = 192;
  sim.yaw_deg = 3;
  sim.focal_px = 256;
  SequenceOptions options;
  options.yaw_mode = YawMode::kAuto;
  options.focal_px = 256;
  options.yaw_step_deg = 0.5;
  SequenceResult r;
  RunSequence(wall, sim, options, &r);
  // Measured: 3.00° on every frame (the search steps 0.5°).
  for (const auto& fr : r.frames) EXPECT_NEAR(fr.yaw_deg, 3, 0.5);
  EXPECT_NEAR(r.velocity.velocity_px_s.x(), 900, 18);
}

TEST(SequencePipeline, RejectsBadInput) {
  SequenceOptions o;
  o.frame_interval_s = 0.03;
  o.shutter = ShutterTimeline::Plain(10'000'000);
  const cv::Mat f(64, 64, CV_32F, cv::Scalar(0.5));
  EXPECT_THROW(DeblurSequence({f}, o), std::invalid_argument);
  EXPECT_THROW(DeblurSequence({f, cv::Mat(32, 32, CV_32F)}, o), std::invalid_argument);
  o.frame_interval_s = -1;
  EXPECT_THROW(DeblurSequence({f, f}, o), std::invalid_argument);
  // An exposure of 500 frame intervals (ms typed as s) is refused before any kernel.
  o.frame_interval_s = 0.03;
  o.shutter = ShutterTimeline::Plain(15'000'000'000);
  try {
    DeblurSequence({f, f}, o);
    ADD_FAILURE() << "accepted an exposure of 500 frame intervals";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("500 frame intervals long; it must be at most 10"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace unshake
