// `unshake kernels` with a Gyroflow fisheye lens profile, end to end: the profile's camera is
// scaled to the photo, and the corner tile's kernel is the one OpenCV's fisheye model gives
// (cv::fisheye::undistortPoints → the analytic rotation of a constant rate →
// cv::fisheye::projectPoints), not the pinhole one of the same K.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <string>
#include <vector>

#include "tool_run.h"

namespace {

namespace fs = std::filesystem;
using unshake::e2e::RunTool;
using unshake::e2e::Slurp;
using unshake::e2e::ToolRun;

// Gyroflow's official GoPro HERO10 Black Wide 16:9 profile (3840x2160), with a readout.
constexpr double kFx = 1796.3208206894308, kFy = 1797.22277342282;
constexpr double kCx = 1919.372365976781, kCy = 1063.171593155705;
const std::vector<double> kCoeffs = {0.034213889574164644, 0.06767320765357862,
                                     -0.07408969996955275, 0.029944425249175583};
constexpr double kReadoutS = 0.0085, kStartS = 10.2, kExposureS = 0.025;
const cv::Vec3d kRateRadS(0.2, 0.9, 0.3);

std::string Profile() {
  nlohmann::json j = {{"name", "GoPro_HERO10 Black_Wide_16by9"},
                      {"calib_dimension", {{"w", 3840}, {"h", 2160}}},
                      {"orig_dimension", {{"w", 3840}, {"h", 2160}}},
                      {"frame_readout_time", kReadoutS * 1e3},
                      {"distortion_model", nullptr},
                      {"fisheye_params",
                       {{"RMS_error", 0.27},
                        {"camera_matrix", {{kFx, 0.0, kCx}, {0.0, kFy, kCy}, {0.0, 0.0, 1.0}}},
                        {"distortion_coeffs", kCoeffs},
                        {"radial_distortion_limit", nullptr}}}};
  return j.dump(2);
}

class LensProfileCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("unshake_lens_cli_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    std::string log = "t,gx,gy,gz\n";
    for (int i = 0; i <= 200; ++i) {
      log += std::to_string(10.0 + i * 0.005) + "," + std::to_string(kRateRadS[0]) + "," +
             std::to_string(kRateRadS[1]) + "," + std::to_string(kRateRadS[2]) + "\n";
    }
    Write("imu.csv", log);
    Write("profile.json", Profile());
    // The photo: a quarter of the calibration size, so the profile is scaled to it.
    std::ofstream pgm(dir_ / "photo.pgm");
    pgm << "P2 960 540 255\n";
    for (int i = 0; i < 960 * 540; ++i) pgm << (i * 37 % 256) << " ";
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }

  // `unshake kernels --report` with `camera`; the report's tiles.
  nlohmann::json Kernels(const std::string& camera) {
    const fs::path report = dir_ / "report.json", out = dir_ / "kernels.png";
    fs::remove(report);
    const ToolRun r = RunTool(
        "kernels --imu " + (dir_ / "imu.csv").string() + " --camera " + (dir_ / camera).string() +
        " --exposure-start " + std::to_string(kStartS) + " --exposure " +
        std::to_string(kExposureS) + " --photo " + (dir_ / "photo.pgm").string() + " -o " +
        out.string() + " --report " + report.string());
    EXPECT_EQ(r.status, 0) << r.err;
    return nlohmann::json::parse(Slurp(report));
  }

  fs::path dir_;
};

// The displacements p - q(t) over the exposure of pixel p (DESIGN.md: row y starts at
// start + y/(H-1) readout; t_ref is the middle row's middle), the camera at scale 1/4: their
// mean (the kernel's centroid) and the longer side of their bounding box (its length).
struct OpenCvKernel {
  cv::Point2d mean_px;
  double span_px;
};

OpenCvKernel OpenCvFisheyeKernel(cv::Point2d p) {
  const double s = 0.25;
  const cv::Matx33d K(kFx * s, 0, (kCx + 0.5) * s - 0.5, 0, kFy * s, (kCy + 0.5) * s - 0.5, 0, 0,
                      1);
  const cv::Mat D(kCoeffs);
  std::vector<cv::Point2d> u;
  cv::fisheye::undistortPoints(std::vector<cv::Point2d>{p}, u, K, D, cv::noArray(), cv::noArray(),
                               cv::TermCriteria(cv::TermCriteria::COUNT, 500, 0));
  const std::vector<cv::Point3d> ray = {{u[0].x, u[0].y, 1.0}};
  const double t_ref = kStartS + kReadoutS / 2 + kExposureS / 2;
  const double row_start = kStartS + p.y / (540 - 1) * kReadoutS;
  constexpr int kSamples = 4096;
  cv::Point2d sum(0, 0), lo(1e9, 1e9), hi(-1e9, -1e9);
  for (int j = 0; j < kSamples; ++j) {
    const double dt = row_start + (j + 0.5) / kSamples * kExposureS - t_ref;
    std::vector<cv::Point2d> q;
    cv::fisheye::projectPoints(ray, q, kRateRadS * dt, cv::Vec3d(0, 0, 0), K, D);
    const cv::Point2d d = p - q[0];
    sum += d;
    lo = {std::min(lo.x, d.x), std::min(lo.y, d.y)};
    hi = {std::max(hi.x, d.x), std::max(hi.y, d.y)};
  }
  return {sum / kSamples, std::max(hi.x - lo.x, hi.y - lo.y)};
}

cv::Point2d Point(const nlohmann::json& a) { return {a[0].get<double>(), a[1].get<double>()}; }

TEST_F(LensProfileCli, CornerTileIsTheFisheyeKernel) {
  const nlohmann::json fisheye = Kernels("profile.json");
  // The same K (scaled) as a pinhole camera.
  Write("pinhole.json", nlohmann::json({{"width", 3840},
                                        {"height", 2160},
                                        {"fx", kFx},
                                        {"fy", kFy},
                                        {"cx", kCx},
                                        {"cy", kCy},
                                        {"readout_s", kReadoutS}})
                            .dump());
  const nlohmann::json pinhole = Kernels("pinhole.json");
  ASSERT_FALSE(fisheye["tiles"].empty());
  ASSERT_FALSE(pinhole["tiles"].empty());
  // The corner tile: its centroid where cv::fisheye's trajectory puts it (measured: 2e-6 px
  // apart), its length that trajectory's plus the splat's pixel (measured: 14 against 13.4).
  const nlohmann::json& corner = fisheye["tiles"][0];
  ASSERT_EQ(corner["tile"], nlohmann::json({0, 0}));
  const OpenCvKernel expected = OpenCvFisheyeKernel(Point(corner["centre_px"]));
  const cv::Point2d ours = Point(corner["centroid_px"]);
  EXPECT_LT(cv::norm(ours - expected.mean_px), 0.01) << ours << " vs " << expected.mean_px;
  const int length = std::max(corner["extent_px"][0].get<int>(), corner["extent_px"][1].get<int>());
  EXPECT_NEAR(length, expected.span_px + 1, 1.5);
  // The pinhole field's corner tile (its grid is finer) is not the fisheye kernel there
  // (measured: 11.9 px off in centroid and length), and its longest kernel is 26 px, not 15.
  const nlohmann::json& pin_corner = pinhole["tiles"][0];
  const OpenCvKernel there = OpenCvFisheyeKernel(Point(pin_corner["centre_px"]));
  const int pin_length =
      std::max(pin_corner["extent_px"][0].get<int>(), pin_corner["extent_px"][1].get<int>());
  EXPECT_GT(cv::norm(Point(pin_corner["centroid_px"]) - there.mean_px) +
                std::fabs(pin_length - (there.span_px + 1)),
            3.0);
  EXPECT_GT(pinhole["max_extent_px"].get<double>(), 1.3 * fisheye["max_extent_px"].get<double>());
}

TEST_F(LensProfileCli, MisspeltCameraKeyIsOneErrorLine) {
  Write("typo.json", R"({"width": 960, "height": 540, "fx": 450, "readout": 0.0085})");
  const fs::path out = dir_ / "k.png";
  const ToolRun r = RunTool("kernels --imu " + (dir_ / "imu.csv").string() + " --camera " +
                            (dir_ / "typo.json").string() + " --exposure-start 10.2" +
                            " --exposure 0.025 -o " + out.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("unknown key \"readout\""), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("typo.json"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

// A profile the kernels cannot honour (an anamorphic stretch, another lens model) is refused in
// one line naming the field, nothing written.
TEST_F(LensProfileCli, UnsupportedProfileIsOneErrorLine) {
  nlohmann::json profile = nlohmann::json::parse(Profile());
  profile["input_horizontal_stretch"] = 1.33;
  Write("anamorphic.json", profile.dump());
  profile["input_horizontal_stretch"] = 1.0;
  profile["distortion_model"] = "poly5";
  Write("poly5.json", profile.dump());
  for (const auto& [file, needle] :
       {std::pair<std::string, std::string>{"anamorphic.json", "input_horizontal_stretch"},
        {"poly5.json", "poly5"}}) {
    const fs::path out = dir_ / "k.png";
    const ToolRun r = RunTool("kernels --imu " + (dir_ / "imu.csv").string() + " --camera " +
                              (dir_ / file).string() + " --exposure-start 10.2" +
                              " --exposure 0.025 -o " + out.string());
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
  }
}

}  // namespace
