// Gyroflow lens profiles read as a camera (sensor/lens_profile.h).
#include "unshake/sensor/lens_profile.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "unshake/util/errors.h"

namespace unshake {
namespace {

std::filesystem::path Write(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "unshake_lens_profile_test";
  std::filesystem::create_directories(dir);
  const auto path = dir / name;
  std::ofstream(path) << text;
  return path;
}

std::string ErrorOf(const std::filesystem::path& path) {
  try {
    ReadCameraJson(path);
  } catch (const ParseError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no ParseError for " << path;
  return "";
}

// Gyroflow's official GoPro HERO10 Black Wide 16:9 profile, its fields as published (the
// compatible_settings list shortened).
constexpr const char* kGoProHero10Wide = R"({
  "name": "GoPro_HERO10 Black_Wide_16by9", "calibrated_by": "Eddy", "camera_brand": "GoPro",
  "camera_model": "Hero10 black", "lens_model": "Wide",
  "calib_dimension":  { "w": 3840, "h": 2160 },
  "orig_dimension":   { "w": 3840, "h": 2160 },
  "output_dimension": { "w": 3840, "h": 2160 },
  "num_images": 30, "fps": 119.88, "official": true,
  "fisheye_params": {
    "RMS_error": 0.2667577846432983,
    "camera_matrix": [
      [ 1796.3208206894308, 0.0,              1919.372365976781 ],
      [ 0.0,                1797.22277342282, 1063.171593155705 ],
      [ 0.0,                0.0,              1.0 ]
    ],
    "distortion_coeffs": [ 0.034213889574164644, 0.06767320765357862, -0.07408969996955275,
                           0.029944425249175583 ],
    "radial_distortion_limit": null
  },
  "identifier": "gopro-hero10black-wide-3840x2160@119880-no-eis",
  "calibrator_version": "1.0.0-rc0", "date": "2022-01-21",
  "compatible_settings": [ { "width": 1920, "height": 1080, "fps": 100.00 } ],
  "frame_readout_time": 8.5, "gyro_lpf": null, "input_horizontal_stretch": 1.0,
  "distortion_model": null, "digital_lens": null
})";

TEST(GyroflowLensProfile, GoProHero10Wide) {
  const Camera c = ReadCameraJson(Write("hero10.json", kGoProHero10Wide));
  EXPECT_EQ(c.width, 3840);
  EXPECT_EQ(c.height, 2160);
  EXPECT_EQ(c.fx, 1796.3208206894308);
  EXPECT_EQ(c.fy, 1797.22277342282);
  EXPECT_EQ(c.cx, 1919.372365976781);
  EXPECT_EQ(c.cy, 1063.171593155705);
  EXPECT_EQ(c.lens.model, LensModel::kFisheye);
  EXPECT_EQ(c.lens.coeffs[0], 0.034213889574164644);
  EXPECT_EQ(c.lens.coeffs[3], 0.029944425249175583);
  EXPECT_EQ(c.readout_ns, 8500000);  // frame_readout_time is in milliseconds
  EXPECT_EQ(c.cam_from_imu, Eigen::Matrix3d::Identity());
  EXPECT_EQ(c.time_offset_ns, 0);
}

// A .gyroflow project holds the profile under "calibration_data"; old standard-model profiles
// flag it with use_opencv_standard and keep it in calib_params.
TEST(GyroflowLensProfile, ProjectFileAndStandardModel) {
  const Camera project = ReadCameraJson(Write("project.gyroflow", R"({"version": 3,
      "calibration_data": {"calib_dimension": {"w": 1920, "h": 1080},
        "fisheye_params": {"camera_matrix": [[870, 0, 941], [0, 878, 544], [0, 0, 1]],
                           "distortion_coeffs": [0.05, 0.01, 0.015, -0.019]}},
      "stabilization": {"fov": 1.0}})"));
  EXPECT_EQ(project.width, 1920);
  EXPECT_EQ(project.lens.model, LensModel::kFisheye);
  EXPECT_EQ(project.fx, 870);
  const Camera standard = ReadCameraJson(Write("standard.json", R"({
      "calib_dimension": {"w": 4000, "h": 3000}, "use_opencv_fisheye": false,
      "fisheye_params": {}, "use_opencv_standard": true,
      "calib_params": {"camera_matrix": [[3100, 0, 2000], [0, 3090, 1500], [0, 0, 1]],
                       "distortion_coeffs": [0.1, -0.2, 0.001, 0.002, 0.05]}})"));
  EXPECT_EQ(standard.lens.model, LensModel::kBrownConrady);
  EXPECT_EQ(standard.lens.coeffs[4], 0.05);
  const Camera named = ReadCameraJson(Write("named.json", R"({
      "calib_dimension": {"w": 3840, "h": 2160}, "distortion_model": "opencv_standard",
      "fisheye_params": {"camera_matrix": [[3000, 0, 1920], [0, 2990, 1080], [0, 0, 1]],
                         "distortion_coeffs": [0.01, -0.02, 0.003, 0.004, 0.0005]},
      "frame_readout_time": 18})"));
  EXPECT_EQ(named.lens.model, LensModel::kBrownConrady);
  EXPECT_EQ(named.readout_ns, 18000000);
}

TEST(GyroflowLensProfile, WhatItCannotHonourIsAnError) {
  auto profile = [](const std::string& extra) {
    return R"({"calib_dimension": {"w": 1920, "h": 1080},
        "fisheye_params": {"camera_matrix": [[870, 0, 941], [0, 878, 544], [0, 0, 1]],
                           "distortion_coeffs": [0.05, 0.01, 0.015, -0.019]})" +
           extra + "}";
  };
  EXPECT_NE(ErrorOf(Write("poly.json", profile(R"(, "distortion_model": "poly3")"))).find("poly3"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Write("stretch.json", profile(R"(, "input_horizontal_stretch": 1.33)")))
                .find("input_horizontal_stretch"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Write("digital.json", profile(R"(, "digital_lens": "gopro_superview")")))
                .find("gopro_superview"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Write("readout.json", profile(R"(, "frame_readout_time": -8.5)")))
                .find("frame_readout_time"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Write("nodim.json", R"({"fisheye_params": {"camera_matrix":
      [[870, 0, 941], [0, 878, 544], [0, 0, 1]], "distortion_coeffs": [0, 0, 0, 0]}})"))
                .find("calib_dimension"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Write("skew.json", R"({"calib_dimension": {"w": 1920, "h": 1080},
      "fisheye_params": {"camera_matrix": [[870, 3, 941], [0, 878, 544], [0, 0, 1]],
                         "distortion_coeffs": [0, 0, 0, 0]}})"))
                .find("camera_matrix"),
            std::string::npos);
}

}  // namespace
}  // namespace unshake
