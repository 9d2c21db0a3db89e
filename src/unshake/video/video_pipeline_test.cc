// The video job against the walking-clip simulator (sim/video_sim.h), which renders the scene
// by ray casting and so checks the kernels' physics independently: the flow's translation, the
// combined kernels, the gains, and the bit-exact pass-through of still frames.
#include "unshake/video/video_pipeline.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "unshake/image/image_io.h"
#include "unshake/image/metrics.h"
#include "unshake/restore/blur_field.h"
#include "unshake/sim/video_sim.h"
#include "unshake/testing/cameras.h"
#include "unshake/video/video_kernels.h"

namespace unshake {
namespace {

constexpr double kFx = 250;  // 320x180, about 65° across

// A plane pattern with detail at every scale (smoothed noise plus a few hard edges).
cv::Mat Texture() {
  cv::Mat t(400, 600, CV_32FC3);
  cv::RNG rng(7);
  rng.fill(t, cv::RNG::UNIFORM, 0.05, 0.95);
  cv::GaussianBlur(t, t, cv::Size(0, 0), 1.5);
  for (int i = 0; i < 30; ++i) {
    const cv::Point a(rng.uniform(0, 600), rng.uniform(0, 400));
    cv::rectangle(t, a, a + cv::Point(rng.uniform(10, 60), rng.uniform(10, 60)),
                  cv::Scalar::all(rng.uniform(0.0, 1.0)), cv::FILLED);
  }
  return t;
}

// The camera turns at a steady, slowly varying rate (rad/s, camera axes) over 1 s from t = 0.
CameraMotion Turning(const Eigen::Vector3d& rate) {
  std::vector<int64_t> t;
  std::vector<Eigen::Vector3d> w;
  for (int i = 0; i <= 200; ++i) {
    t.push_back(i * 5000000LL);
    w.push_back(rate * (1 + 0.3 * std::sin(i * 0.05)));
  }
  return CameraMotion(t, w);
}

struct Clip {
  Camera camera = testing::CentredCamera(320, 180, kFx, 0.015);
  WalkingClipOptions options;
  std::vector<SimulatedFrame> frames;
  std::vector<FrameTime> times;
  ImuLog log{
      SensorSeries{{0, 1}, {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()}}, {}, {}, "none"};
};

Clip MakeClip(const Eigen::Vector3d& rate, double speed_m_s, int frames) {
  Clip c;
  c.options.frames = frames;
  c.options.first_exposure_start_s = 0.1;
  c.options.velocity_m_s = Eigen::Vector3d(speed_m_s, 0, 0);
  c.options.bob_amplitude_m = speed_m_s > 0 ? 0.005 : 0;
  c.options.exposure_s = 0.025;
  c.options.noise_sigma = 0.002;
  const CameraMotion motion = Turning(rate);
  c.frames = SimulateWalkingClip(Texture(), motion, c.camera, c.options);
  for (const auto& f : c.frames)
    c.times.push_back({f.exposure.start_ns, f.exposure.duration_ns, f.exposure.readout_ns});
  // The same rotation as a gyro log (camera axes = IMU axes, one clock).
  SensorSeries gyro;
  for (int i = 0; i <= 200; ++i) {
    gyro.t_ns.push_back(i * 5000000LL);
    gyro.values.push_back(motion.RateCam(i * 5000000LL));
  }
  c.log = ImuLog(gyro, {}, {}, "test");
  return c;
}

VideoOptions Options(const Camera& camera) {
  VideoOptions o;
  o.camera = camera;
  o.tile_px = 64;
  return o;
}

std::vector<cv::Mat> Blurred(const Clip& c) {
  std::vector<cv::Mat> blurred;
  for (const auto& f : c.frames) blurred.push_back(f.blurred);
  return blurred;
}

// The video job on the clip's blurred frames, with its own log and times.
VideoResult RunJob(const Clip& c, MemoryFrameSink& sink) {
  auto source = MemoryFrameSource(Blurred(c));
  return DeblurVideo(*source, TimingFromTable(c.times), c.log, Options(c.camera), sink);
}

TEST(VideoSim, StillCameraRendersTheSharpView) {
  const Clip c = MakeClip(Eigen::Vector3d::Zero(), 0, 1);
  // Noise aside, a still camera's blurred frame is its sharp view.
  cv::Mat difference;
  cv::absdiff(c.frames[0].blurred, c.frames[0].sharp, difference);
  EXPECT_LT(cv::mean(difference)[0], 0.003);
  EXPECT_GT(cv::mean(difference)[0], 0.0005);  // and the noise is there
}

TEST(FlowTranslation, RecoversTheWalkingSpeed) {
  const Clip c = MakeClip(Eigen::Vector3d(0.05, -0.1, 0.02), 1.5, 2);
  FlowTranslationOptions flow;
  auto grey = [](const cv::Mat& linear) {
    cv::Mat g, out;
    cv::cvtColor(QuantizeLikeFile(linear), g, cv::COLOR_BGR2GRAY);
    cv::Mat srgb = EncodeForWriting(g, {});
    return srgb;
  };
  const PairFlow pair = ComputePairFlow(grey(c.frames[0].blurred), grey(c.frames[1].blurred), flow);
  const CameraMotion motion = CameraMotion::FromGyro(c.log, 0, 400000000, {});
  const TranslationField field =
      ResidualVelocity(pair.forward, pair.trusted_a, pair.downscale, motion, c.camera,
                       c.frames[0].exposure, c.frames[1].exposure, 5, 3);
  // The plane at 2.75 m moves past at f·v/Z px/s, the other way.
  const double truth = -kFx * 1.5 / c.options.plane_depth_m;
  EXPECT_NEAR(field.median_px_s.x(), truth, 0.05 * std::fabs(truth));
  EXPECT_NEAR(field.median_px_s.y(), 0, 0.1 * std::fabs(truth));  // the bob is slow
  for (double fraction : field.trusted_fraction) EXPECT_GT(fraction, 0.3);
}

TEST(VideoKernels, RotationPlusTranslationMatchTheSimulator) {
  const Clip c = MakeClip(Eigen::Vector3d(0.1, -0.2, 0.03), 1.5, 1);
  const SimulatedFrame& f = c.frames[0];
  const CameraMotion motion = CameraMotion::FromGyro(c.log, 0, 400000000, {});
  const cv::Size grid = VideoTileGrid(motion, c.camera, f.exposure, 40);
  TranslationField truth;
  truth.tiles_x = grid.width, truth.tiles_y = grid.height;
  truth.velocity_px_s.assign(grid.area(), Eigen::Vector2d(-kFx * 1.5 / c.options.plane_depth_m, 0));
  const cv::Rect inner(20, 20, 280, 140);  // away from the frame's replicated border
  const double combined =
      Psnr(f.blurred(inner),
           ApplyKernelField(
               f.sharp, BuildVideoKernelField(motion, c.camera, f.exposure, grid, truth))(inner));
  const double rotation_only = Psnr(
      f.blurred(inner),
      ApplyKernelField(f.sharp, BuildVideoKernelField(motion, c.camera, f.exposure, grid))(inner));
  EXPECT_GT(combined, 40);  // noise 0.002 alone allows ~54 dB
  EXPECT_LT(rotation_only, combined - 8);
}

TEST(VideoPipeline, WalkingClipGainsOnEveryFrame) {
  // About 7 px of blur: the camera turns one way while it walks the other.
  const Clip c = MakeClip(Eigen::Vector3d(0.3, 0.5, 0.03), 2.0, 5);
  const std::vector<cv::Mat> blurred = Blurred(c);
  MemoryFrameSink sink;
  const VideoResult result = RunJob(c, sink);
  ASSERT_EQ(result.frames, 5);
  double mean_gain = 0;
  for (int i = 0; i < 5; ++i) {
    const double gain = Psnr(c.frames[i].sharp, sink.frames[i]) -
                        Psnr(c.frames[i].sharp, QuantizeLikeFile(blurred[i]));
    EXPECT_GT(gain, 1.0) << "frame " << i << " " << result.report["frames"][i].dump();
    mean_gain += gain / 5;
  }
  EXPECT_GT(mean_gain, 3.0);
  EXPECT_EQ(result.report["frames"].size(), 5u);
  EXPECT_TRUE(result.report["frames"][2].contains("translation"));
}

TEST(VideoPipeline, StillFramesPassThroughBitForBit) {
  const Clip c = MakeClip(Eigen::Vector3d::Zero(), 0, 3);
  const std::vector<cv::Mat> blurred = Blurred(c);
  MemoryFrameSink sink;
  const VideoResult result = RunJob(c, sink);
  EXPECT_EQ(result.skipped, 3);
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(sink.passed_through[i]);
    cv::Mat a = EncodeForWriting(blurred[i], {}), b = EncodeForWriting(sink.frames[i], {});
    EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0) << "frame " << i;
    EXPECT_EQ(result.report["frames"][i]["guard"]["decision"], "skipped");
  }
}

TEST(VideoPipeline, MissingFrameTimeIsAnError) {
  const Clip c = MakeClip(Eigen::Vector3d::Zero(), 0, 2);
  auto source = MemoryFrameSource({c.frames[0].blurred, c.frames[1].blurred});
  MemoryFrameSink sink;
  EXPECT_THROW(DeblurVideo(*source, TimingFromTable({c.times[0]}), c.log, Options(c.camera), sink),
               std::invalid_argument);
}

TEST(VideoPipeline, ALogOfAnotherClockIsAnError) {
  const Clip c = MakeClip(Eigen::Vector3d(0.1, 0.1, 0), 1.0, 2);
  std::vector<FrameTime> late = c.times;
  for (FrameTime& t : late) t.exposure_start_ns += SecondsToNs(1000);  // beyond the 1 s log
  auto source = MemoryFrameSource({c.frames[0].blurred, c.frames[1].blurred});
  MemoryFrameSink sink;
  EXPECT_THROW(DeblurVideo(*source, TimingFromTable(late), c.log, Options(c.camera), sink),
               std::invalid_argument);
}

TEST(VideoPipeline, ABlurBeyondAQuarterOfTheFramePassesThrough) {
  // About 40 rad/s (a camera thrown): kernels far wider than the frame. No allocation of them,
  // no crash: the input.
  const Clip c = MakeClip(Eigen::Vector3d(0.1, 0.1, 0), 1.0, 2);
  SensorSeries gyro = c.log.gyro_rad_s();
  for (auto& w : gyro.values) w *= 300;
  auto source = MemoryFrameSource({c.frames[0].blurred, c.frames[1].blurred});
  MemoryFrameSink sink;
  const VideoResult r = DeblurVideo(*source, TimingFromTable(c.times), ImuLog(gyro, {}, {}, "spun"),
                                    Options(c.camera), sink);
  EXPECT_EQ(r.skipped, 2);
  EXPECT_TRUE(sink.passed_through[0] && sink.passed_through[1]);
}

TEST(VideoPipeline, NumbersBeyondPhysicalSenseAreErrors) {
  const Clip c = MakeClip(Eigen::Vector3d(0.1, 0.1, 0), 1.0, 2);
  SensorSeries gyro = c.log.gyro_rad_s();
  gyro.values[10] = Eigen::Vector3d(1e308, 0, 0);
  auto source = MemoryFrameSource(Blurred(c));
  MemoryFrameSink sink;
  EXPECT_THROW(DeblurVideo(*source, TimingFromTable(c.times), ImuLog(gyro, {}, {}, "absurd"),
                           Options(c.camera), sink),
               std::invalid_argument);
  VideoOptions huge_focal = Options(c.camera);
  huge_focal.camera.fx = huge_focal.camera.fy = 1e308;
  auto again = MemoryFrameSource(Blurred(c));
  EXPECT_THROW(DeblurVideo(*again, TimingFromTable(c.times), c.log, huge_focal, sink),
               std::invalid_argument);
  EXPECT_TRUE(sink.frames.empty());
}

}  // namespace
}  // namespace unshake
