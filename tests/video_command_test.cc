// `unshake video` through the command line: a simulated walking clip as frame%03d.png with a
// frame-times CSV, camera JSON and gyro CSV (as the issue's users give it), and a real GoPro
// MP4 with its own GPMF gyro.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "tool_run.h"
#include "unshake/image/image_io.h"
#include "unshake/image/metrics.h"
#include "unshake/sim/video_sim.h"
#include "unshake/testing/cameras.h"
#include "unshake/testing/test_data.h"
#include "unshake/video/video_file.h"

namespace unshake::e2e {
namespace {

namespace fs = std::filesystem;

// Writes a 4-frame clip (320x180) and its inputs into `dir`; returns the sharp frames.
std::vector<cv::Mat> WriteClip(const fs::path& dir) {
  fs::create_directories(dir);
  const Camera camera = testing::CentredCamera(320, 180, 250, 0.015);
  cv::Mat texture(300, 500, CV_32FC3);
  cv::RNG rng(3);
  rng.fill(texture, cv::RNG::UNIFORM, 0.05, 0.95);
  cv::GaussianBlur(texture, texture, cv::Size(0, 0), 1.5);
  std::vector<int64_t> t;
  std::vector<Eigen::Vector3d> w;
  std::ofstream gyro(dir / "gyro.csv");
  gyro << "t,gx,gy,gz\n";
  for (int i = 0; i <= 100; ++i) {
    t.push_back(i * 5000000LL);
    w.emplace_back(0.3, 0.5, 0.03);
    gyro << i * 0.005 << ",0.3,0.5,0.03\n";
  }
  WalkingClipOptions o;
  o.frames = 4;
  o.first_exposure_start_s = 0.1;
  o.exposure_s = 0.025;
  o.velocity_m_s = Eigen::Vector3d(2.0, 0, 0);
  o.noise_sigma = 0.002;
  const auto frames = SimulateWalkingClip(texture, CameraMotion(t, w), camera, o);
  std::ofstream times(dir / "times.csv");
  times << "frame,exposure_start_s,exposure_s\n";
  std::vector<cv::Mat> sharp;
  for (int i = 0; i < 4; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "frame%03d.png", i);
    WriteImage(dir / name, frames[i].blurred);
    times << i << "," << frames[i].exposure.start_ns * 1e-9 << "," << o.exposure_s << "\n";
    sharp.push_back(frames[i].sharp);
  }
  std::ofstream(dir / "camera.json")
      << R"({"width": 320, "height": 180, "fx": 250, "readout_s": 0.015})";
  return sharp;
}

TEST(VideoCommand, DeblursAFramePatternAndReportsEachFrame) {
  const fs::path dir = fs::temp_directory_path() / ("unshake_video_" + std::to_string(::getpid()));
  const std::vector<cv::Mat> sharp = WriteClip(dir);
  fs::create_directories(dir / "out");
  const std::string d = dir.string();
  const ToolRun r = RunTool("video " + d + "/frame%03d.png -o " + d + "/out/out%03d.png --imu " +
                            d + "/gyro.csv --camera " + d + "/camera.json --frame-times " + d +
                            "/times.csv --report " + d + "/report.json");
  ASSERT_EQ(r.status, 0) << r.err;
  for (int i = 0; i < 4; ++i) {
    char in[32], out[32];
    std::snprintf(in, sizeof in, "/frame%03d.png", i);
    std::snprintf(out, sizeof out, "/out/out%03d.png", i);
    const double before = Psnr(sharp[i], ReadImage(d + in)),
                 after = Psnr(sharp[i], ReadImage(d + out));
    EXPECT_GT(after, before + 1) << "frame " << i;
  }
  const nlohmann::json report = nlohmann::json::parse(Slurp(dir / "report.json"));
  EXPECT_EQ(report["frames"].size(), 4u);
  EXPECT_EQ(report["summary"]["frames"], 4);
  EXPECT_TRUE(report["frames"][1].contains("translation"));
  EXPECT_TRUE(report["frames"][1]["guard"].contains("decision"));

  // An output onto the input is refused, and nothing is written.
  const ToolRun onto =
      RunTool("video " + d + "/frame%03d.png -o " + d + "/frame%03d.png --imu " + d +
              "/gyro.csv --camera " + d + "/camera.json --frame-times " + d + "/times.csv");
  EXPECT_EQ(onto.status, 2);
  EXPECT_NE(onto.err.find("error"), std::string::npos);
  // A report onto an input frame is refused, and the frame is untouched.
  const std::string frame2 = Slurp(dir / "frame002.png");
  const ToolRun report_onto =
      RunTool("video " + d + "/frame%03d.png -o " + d + "/out/r%03d.png --imu " + d +
              "/gyro.csv --camera " + d + "/camera.json --frame-times " + d +
              "/times.csv --report " + d + "/frame002.png");
  EXPECT_EQ(report_onto.status, 2);
  EXPECT_EQ(Slurp(dir / "frame002.png"), frame2);
  EXPECT_FALSE(fs::exists(dir / "out" / "r000.png"));
  // Too few frame times: one line, exit 2, no partial output.
  std::ofstream(dir / "short.csv") << "frame,exposure_start_s,exposure_s\n0,0.1,0.025\n";
  const ToolRun short_times =
      RunTool("video " + d + "/frame%03d.png -o " + d + "/out/x%03d.png --imu " + d +
              "/gyro.csv --camera " + d + "/camera.json --frame-times " + d + "/short.csv");
  EXPECT_EQ(short_times.status, 2);
  EXPECT_FALSE(fs::exists(dir / "out" / "x000.png"));
  fs::remove_all(dir);
}

// --noise sets every frame's noise (compressed frames read low; docs/video.md), and a noise
// beyond sense is one error line, exit 2, with nothing written.
TEST(VideoCommand, NoiseFlagSetsEveryFramesNoise) {
  const fs::path dir =
      fs::temp_directory_path() / ("unshake_video_noise_" + std::to_string(::getpid()));
  WriteClip(dir);
  fs::create_directories(dir / "out");
  const std::string d = dir.string();
  const std::string inputs = "video " + d + "/frame%03d.png --imu " + d + "/gyro.csv --camera " +
                             d + "/camera.json --frame-times " + d + "/times.csv";
  const ToolRun r =
      RunTool(inputs + " -o " + d + "/out/n%03d.png --noise 0.01 --report " + d + "/n.json");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json report = nlohmann::json::parse(Slurp(dir / "n.json"));
  int deblurred = 0;
  for (const auto& frame : report["frames"]) {
    if (frame["guard"]["decision"] != "deblurred") continue;
    EXPECT_EQ(frame["noise_sigma"], 0.01);
    ++deblurred;
  }
  EXPECT_EQ(deblurred, 4);
  for (const std::string bad : {"nan", "0.7", "inf"}) {
    const ToolRun refused = RunTool(inputs + " -o " + d + "/out/b%03d.png --noise " + bad +
                                    " --report " + d + "/b.json");
    EXPECT_EQ(refused.status, 2) << bad;
    EXPECT_NE(refused.err.find("--noise"), std::string::npos) << refused.err;
    EXPECT_FALSE(fs::exists(dir / "out" / "b000.png")) << bad;
    EXPECT_FALSE(fs::exists(dir / "b.json")) << bad;
  }
  fs::remove_all(dir);
}

TEST(VideoCommand, GoProMp4UsesItsOwnGyroAndKeepsEveryFrame) {
  UNSHAKE_REQUIRE_DATA(karma, "gopro_gpmf/karma.mp4");
  const fs::path dir = fs::temp_directory_path() / ("unshake_karma_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "camera.json") << R"({"width": 854, "height": 480, "fx": 400})";
  // Frames 100..102 restored, the other 359 pass through: every frame comes out.
  const ToolRun r = RunTool("video " + karma.string() + " -o " + (dir / "out.mp4").string() +
                            " --camera " + (dir / "camera.json").string() +
                            " --frames 100:102 --report " + (dir / "report.json").string());
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json report = nlohmann::json::parse(Slurp(dir / "report.json"));
  EXPECT_EQ(report["summary"]["frames"], 362);
  EXPECT_TRUE(report["frames"][101]["guard"].contains("decision"));
  EXPECT_EQ(report["frames"][50]["guard"]["reason"], "outside --frames");
  const VideoFileInfo in = ProbeVideoFile(karma), out = ProbeVideoFile(dir / "out.mp4");
  EXPECT_EQ(out.frames, in.frames);
  EXPECT_EQ(out.width, in.width);
  EXPECT_NEAR(out.frame_rate_hz, in.frame_rate_hz, 1e-3);
  EXPECT_EQ(out.has_audio, in.has_audio);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace unshake::e2e
