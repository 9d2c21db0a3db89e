#include "unshake/sensor/camera_limits.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "unshake/testing/test_files.h"
#include "unshake/util/errors.h"

namespace unshake {
namespace {

struct OutOfRange {
  std::string json;   // a camera JSON with one field out of its range
  std::string field;  // what the error must name
  std::string range;  // and its range
};

// Every field outside its physical range is a ParseError naming the file, the field, the value
// and the range; before it, widths of 1e300 were cast to int and time offsets overflowed int64.
TEST(CameraLimits, EachFieldOutOfRangeNamesFieldFileAndRange) {
  const std::string base = R"("width": 1000, "height": 500, "fx": 800)";
  const std::vector<OutOfRange> cases = {
      {R"({"width": 1e300, "height": 500, "fx": 800})", "\"width\" = 1e+300 px", "[1, 65536] px"},
      {R"({"width": 1000, "height": 70000, "fx": 800})", "\"height\" = 70000 px", "[1, 65536]"},
      {R"({"width": 1000, "height": 500, "fx": 1e12})", "fx = 1e+12 px", "[10, 1e+06] px"},
      {R"({"width": 1000, "height": 500, "fx": 1e-3})", "fx = 0.001 px", "[10, 1e+06] px"},
      {R"({"width": 1000, "height": 500, "fx": 800, "fy": 2e6})", "fy = 2e+06 px", "[10, 1e+06]"},
      {"{" + base + R"(, "cx": 1e308})", "cx = 1e+308 px", "[-1000, 1999] px"},
      {"{" + base + R"(, "cy": -5000})", "cy = -5000 px", "[-1000, 1499] px"},
      {"{" + base + R"(, "readout_s": 20})", "\"readout_s\" = 20 s", "[0, 1] s"},
      {"{" + base + R"(, "time_offset_s": 1e300})", "\"time_offset_s\" = 1e+300 s",
       "[-9e+09, 9e+09] s"},
      {"{" + base + R"(, "distortion_model": "fisheye", "distortion_coeffs": [1e3, 0, 0, 0]})",
       "coefficient k1 = 1000", "[-100, 100]"},
      {"{" + base +
           R"(, "distortion_model": "brown-conrady", "distortion_coeffs": [0, 0, 5, 0, 0]})",
       "coefficient p1 = 5", "[-1, 1]"},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const auto path = testing::WriteTestFile("unshake_camera_limits_test",
                                             "camera" + std::to_string(i) + ".json", cases[i].json);
    try {
      ReadCameraJson(path);
      ADD_FAILURE() << "accepted " << cases[i].json;
    } catch (const ParseError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(path.string()), std::string::npos) << what;
      EXPECT_NE(what.find(cases[i].field), std::string::npos) << what;
      EXPECT_NE(what.find(cases[i].range), std::string::npos) << what;
    }
  }
}

TEST(CameraLimits, RealCamerasAreInRange) {
  Camera phone;  // the Shield tablet (DeepGyro)
  phone.width = 1920;
  phone.height = 1080;
  phone.fx = phone.fy = 1558.69;
  phone.cx = 939.65;
  phone.cy = 518.41;
  phone.readout_ns = 24494400;
  phone.time_offset_ns = 1700000000000000000;  // an epoch clock against a boot clock
  EXPECT_NO_THROW(RequireCameraInRange(phone));
  Camera gopro = phone;  // GoPro HERO10 Wide, Gyroflow's profile
  gopro.width = 3840;
  gopro.height = 2160;
  gopro.fx = 1796.3;
  gopro.fy = 1797.2;
  gopro.lens.model = LensModel::kFisheye;
  gopro.lens.coeffs = {0.0342, 0.0677, -0.0741, 0.0299, 0};
  EXPECT_NO_THROW(RequireCameraInRange(gopro));
}

}  // namespace
}  // namespace unshake
