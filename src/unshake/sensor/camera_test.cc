#include "unshake/sensor/camera.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "unshake/util/errors.h"

namespace unshake {
namespace {

std::filesystem::path Write(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "unshake_camera_test";
  std::filesystem::create_directories(dir);
  const auto path = dir / name;
  std::ofstream(path) << text;
  return path;
}

std::string ParseErrorMessage(const std::filesystem::path& path) {
  try {
    ReadCameraJson(path);
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no ParseError for " << path;
  return "";
}

TEST(CameraJson, Defaults) {
  const Camera c =
      ReadCameraJson(Write("min.json", R"({"width": 4032, "height": 3024, "fx": 3100})"));
  EXPECT_EQ(c.width, 4032);
  EXPECT_EQ(c.height, 3024);
  EXPECT_EQ(c.fy, 3100);
  EXPECT_EQ(c.cx, 2015.5);
  EXPECT_EQ(c.cy, 1511.5);
  EXPECT_EQ(c.cam_from_imu, Eigen::Matrix3d::Identity());
  EXPECT_EQ(c.time_offset_ns, 0);
  EXPECT_EQ(c.readout_ns, 0);
}

TEST(CameraJson, AllFields) {
  const Camera c = ReadCameraJson(Write("full.json", R"({"width": 100, "height": 50, "fx": 90,
      "fy": 91, "cx": 40, "cy": 20, "imu_to_camera": [[0,-1,0],[1,0,0],[0,0,1]],
      "time_offset_s": 0.031, "readout_s": 0.0187})"));
  EXPECT_EQ(c.fy, 91);
  EXPECT_EQ(c.cx, 40);
  EXPECT_EQ(c.cam_from_imu(0, 1), -1);
  EXPECT_EQ(c.cam_from_imu(1, 0), 1);
  EXPECT_EQ(c.time_offset_ns, 31000000);
  EXPECT_EQ(c.readout_ns, 18700000);
}

TEST(CameraJson, Errors) {
  // A reflection (determinant -1) is not a rotation.
  const std::string reflection = ParseErrorMessage(Write("refl.json", R"({"width": 100,
      "height": 50, "fx": 90, "imu_to_camera": [[1,0,0],[0,0,1],[0,1,0]]})"));
  EXPECT_NE(reflection.find("imu_to_camera"), std::string::npos) << reflection;
  const std::string zero_fx =
      ParseErrorMessage(Write("zerofx.json", R"({"width": 100, "height": 50, "fx": 0})"));
  EXPECT_NE(zero_fx.find("\"fx\""), std::string::npos) << zero_fx;
  const std::string bad = ParseErrorMessage(Write("bad.json", R"({"width": 100, "height": )"));
  EXPECT_NE(bad.find("JSON"), std::string::npos) << bad;
  EXPECT_THROW(ReadCameraJson("/nonexistent/cam.json"), IoError);
}

// Without fx the focal length is unknown (0) for a photo's EXIF to give; nothing else may use it.
TEST(CameraJson, NoFocalLengthIsLeftForExif) {
  const Camera c = ReadCameraJson(Write("nofx.json", R"({"width": 4000, "height": 3000})"));
  EXPECT_EQ(c.fx, 0);
  EXPECT_EQ(c.fy, 0);
  EXPECT_THROW(c.Validate(), std::invalid_argument);
  // 26 mm (35 mm equivalent) on a 4:3 frame: the diagonal 5000 px over 43.27 mm.
  EXPECT_NEAR(FocalPxFrom35mm(26, 4000, 3000), 26 * 5000 / std::hypot(36.0, 24.0), 1e-9);
  EXPECT_NEAR(FocalPxFrom35mm(26, 4000, 3000), 3004.6, 0.1);
  EXPECT_THROW(FocalPxFrom35mm(0, 4000, 3000), std::invalid_argument);
  EXPECT_THROW(FocalPxFrom35mm(NAN, 4000, 3000), std::invalid_argument);
}

// A misspelt key would leave its default silently: it is an error that names the key.
TEST(CameraJson, UnknownKeysAreErrors) {
  const std::string readout = ParseErrorMessage(
      Write("readout.json", R"({"width": 100, "height": 50, "fx": 90, "readout": 0.02})"));
  EXPECT_NE(readout.find("unknown key \"readout\""), std::string::npos) << readout;
  EXPECT_NE(readout.find("did you mean \"readout_s\""), std::string::npos) << readout;
  const std::string offset = ParseErrorMessage(
      Write("offset.json", R"({"width": 100, "height": 50, "fx": 90, "time_offset": 0.01})"));
  EXPECT_NE(offset.find("\"time_offset\""), std::string::npos) << offset;
  EXPECT_NE(offset.find("time_offset_s"), std::string::npos) << offset;
  // The record `unshake calibrate` writes beside the camera is read back without complaint.
  EXPECT_NO_THROW(ReadCameraJson(Write("calibrated.json", R"({"width": 100, "height": 50,
      "fx": 90, "calibration": {"median_error_px": 0.4}})")));
}

TEST(CameraJson, FisheyeAndBrownConrady) {
  const Camera f = ReadCameraJson(Write("fisheye.json", R"({"width": 1920, "height": 1080,
      "fx": 900, "distortion_model": "fisheye", "distortion_coeffs": [0.03, 0.07, -0.07, 0.03]})"));
  EXPECT_EQ(f.lens.model, LensModel::kFisheye);
  EXPECT_EQ(f.lens.coeffs[2], -0.07);
  const Camera b = ReadCameraJson(Write("bc.json", R"({"width": 640, "height": 480, "fx": 600,
      "distortion_model": "brown-conrady", "distortion_coeffs": [-0.2, 0.05, 0.001, 0, 0.01]})"));
  EXPECT_EQ(b.lens.model, LensModel::kBrownConrady);
  EXPECT_EQ(b.lens.coeffs[4], 0.01);
  // Written and read back: the same lens.
  const auto path = Write("roundtrip.json", "");
  WriteCameraJson(path, f);
  const Camera back = ReadCameraJson(path);
  EXPECT_EQ(back.lens.model, f.lens.model);
  EXPECT_EQ(back.lens.coeffs, f.lens.coeffs);
  EXPECT_TRUE(ReadCameraJson(Write("pin.json", R"({"width": 64, "height": 48, "fx": 60})"))
                  .lens.is_pinhole());
}

TEST(CameraJson, DistortionErrors) {
  const std::string three = ParseErrorMessage(Write("three.json", R"({"width": 64, "height": 48,
      "fx": 60, "distortion_model": "fisheye", "distortion_coeffs": [0.1, 0.2, 0.3]})"));
  EXPECT_NE(three.find("4 numbers"), std::string::npos) << three;
  const std::string model = ParseErrorMessage(Write("model.json", R"({"width": 64, "height": 48,
      "fx": 60, "distortion_model": "poly5", "distortion_coeffs": [0.1]})"));
  EXPECT_NE(model.find("poly5"), std::string::npos) << model;
  const std::string orphan = ParseErrorMessage(Write("orphan.json", R"({"width": 64,
      "height": 48, "fx": 60, "distortion_coeffs": [0.1, 0, 0, 0]})"));
  EXPECT_NE(orphan.find("distortion_model"), std::string::npos) << orphan;
  // A rational term (k4 of OpenCV's 8) is not modelled: refused, not dropped.
  const std::string rational = ParseErrorMessage(Write("rational.json", R"({"width": 64,
      "height": 48, "fx": 60, "distortion_model": "brown-conrady",
      "distortion_coeffs": [-0.2, 0.05, 0, 0, 0, 0.3, 0, 0]})"));
  EXPECT_NE(rational.find("distortion_coeffs\"[5]"), std::string::npos) << rational;
  // θd = θ (1 − 0.3 θ²) stops growing at θ = 1.05 rad (θd = 0.70): a 1000 px wide frame at
  // fx = 300 reaches θd = 1.67 at its corners, which no ray reaches.
  const std::string folded = ParseErrorMessage(Write("folded.json", R"({"width": 1000,
      "height": 800, "fx": 300, "distortion_model": "fisheye",
      "distortion_coeffs": [-0.3, 0, 0, 0]})"));
  EXPECT_NE(folded.find("no inverse"), std::string::npos) << folded;
}

TEST(Camera, ScalingKeepsTheLens) {
  Camera c;
  c.width = 3840;
  c.height = 2160;
  c.fx = c.fy = 1796;
  c.cx = 1919.4;
  c.cy = 1063.2;
  c.lens.model = LensModel::kFisheye;
  c.lens.coeffs = {0.034, 0.068, -0.074, 0.030, 0};
  const Camera s = c.Scaled(0.25);
  // The same ray lands at the same place of the frame: p_small = (p_big + 0.5) / 4 - 0.5.
  const Eigen::Vector3d ray(0.9, -0.4, 1.0);
  const Eigen::Vector2d big = c.RayToPixel(ray), small = s.RayToPixel(ray);
  EXPECT_NEAR(small.x(), (big.x() + 0.5) * 0.25 - 0.5, 1e-9);
  EXPECT_NEAR(small.y(), (big.y() + 0.5) * 0.25 - 0.5, 1e-9);
  const Eigen::Vector3d back = s.PixelToRay(small);
  EXPECT_NEAR((back / back.z() - ray).norm(), 0, 1e-9);
}

}  // namespace
}  // namespace unshake
