#include "unshake/sensor/camera.h"

#include <gtest/gtest.h>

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
  const Camera c = ReadCameraJson(Write("min.json", R"({"width": 4032, "height": 3024, "fx": 3100})"));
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
  const std::string no_fx = ParseErrorMessage(Write("nofx.json", R"({"width": 100, "height": 50})"));
  EXPECT_NE(no_fx.find("\"fx\""), std::string::npos) << no_fx;
  const std::string bad = ParseErrorMessage(Write("bad.json", R"({"width": 100, "height": )"));
  EXPECT_NE(bad.find("JSON"), std::string::npos) << bad;
  EXPECT_THROW(ReadCameraJson("/nonexistent/cam.json"), IoError);
}

}  // namespace
}  // namespace unshake
