// `unshake calibrate` end to end: a photo series rendered from a real picture, turning as a real
// phone gyro log says, written to PNG files; the tool must find fx within 2% and the exact axis
// permutation. And its bad input: one error line, exit 2, no output file.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "tool_run.h"
#include "unshake/image/image_io.h"
#include "unshake/sensor/camera.h"
#include "unshake/sensor/imu_readers.h"
#include "unshake/testing/cameras.h"
#include "unshake/testing/rotated_views.h"
#include "unshake/testing/test_data.h"

namespace unshake {
namespace {

namespace fs = std::filesystem;

using e2e::RunTool;
using e2e::Slurp;
using e2e::ToolRun;

class CalibrateCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("unshake_calibrate_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  ToolRun Run(const std::string& args) { return RunTool("calibrate " + args); }

  // Renders `n` photos 0.35 s apart from 20 s into the log; returns their paths in order.
  std::string RenderSeries(const fs::path& world, const fs::path& log_path, const Camera& truth,
                           int n) {
    const ImuLog log = ReadImuLog(log_path, ImuFormat::kNsTsv);
    for (int k = 0; k < n; ++k) times_.push_back(log.begin_ns() + SecondsToNs(20.0 + 0.35 * k));
    std::vector<int64_t> camera_times;  // the views are rendered on the camera clock
    for (int64_t t : times_) camera_times.push_back(t + truth.time_offset_ns);
    const auto views = testing::RenderRotatedViews(ReadImage(world), 300, log, truth, camera_times);
    std::string list;
    for (int k = 0; k < n; ++k) {
      const fs::path p = dir_ / ("photo" + std::to_string(k) + ".png");
      WriteImage(p, views.photos[k]);
      list += p.string() + " ";
      camera_times_s_.push_back(camera_times[k] * 1e-9);
    }
    return list;
  }

  void ExpectError(const std::string& args, const std::string& needle, const fs::path& output) {
    const ToolRun r = Run(args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(r.err.rfind("unshake: error: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos)
        << "expected \"" << needle << "\" in: " << r.err;
    EXPECT_FALSE(fs::exists(output)) << output;
    for (const auto& e : fs::directory_iterator(dir_)) {
      EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
    }
  }

  fs::path dir_;
  std::vector<int64_t> times_;
  std::vector<double> camera_times_s_;
};

TEST_F(CalibrateCommand, RecoversFocalAndAxesFromPhotoFiles) {
  UNSHAKE_REQUIRE_DATA(world, "demo_images/astronaut.png");
  UNSHAKE_REQUIRE_DATA(log_path, "phone_gyro/gyro_train.txt");
  Camera truth = testing::CentredCamera(240, 180, 230);
  truth.cam_from_imu << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // proper, not the identity
  truth.time_offset_ns = SecondsToNs(-250000.0);      // a camera clock of its own
  ASSERT_GT(truth.cam_from_imu.determinant(), 0);
  const std::string photos = RenderSeries(world, log_path, truth, 7);
  // Named by file name, out of order, with a header and a comment.
  std::ofstream t(dir_ / "t.csv");
  t << "# photo, mid-exposure time (s, camera clock)\nphoto,t\n";
  for (int k = 6; k >= 0; --k) {
    char line[128];
    std::snprintf(line, sizeof line, "photo%d.png,%.9f\n", k, camera_times_s_[k]);
    t << line;
  }
  t.close();
  const fs::path out = dir_ / "camera.json";
  // The given offset is 30 ms off; the default search finds it.
  const ToolRun r = Run(photos + "--imu " + log_path.string() + " --imu-format tsv --timestamps " +
                        (dir_ / "t.csv").string() + " --time-offset -249999.97 -o " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const Camera c = ReadCameraJson(out);
  EXPECT_NEAR(c.fx, 230, 230 * 0.02) << r.out;
  EXPECT_EQ(c.fy, c.fx);
  EXPECT_TRUE(c.cam_from_imu.isApprox(truth.cam_from_imu)) << c.cam_from_imu << "\n" << r.out;
  EXPECT_NEAR((c.time_offset_ns - truth.time_offset_ns) * 1e-9, 0, 0.001) << r.out;
  const auto j = nlohmann::json::parse(Slurp(out));
  ASSERT_EQ(j["calibration"]["candidates"].size(), 24u);
  EXPECT_LT(j["calibration"]["candidates"][0]["median_error_px"].get<double>(),
            j["calibration"]["candidates"][1]["median_error_px"].get<double>());
  // Told to trust the wrong offset, the same photos give a clearly wrong fx: the search matters.
  const ToolRun fixed = Run(photos + "--imu " + log_path.string() +
                            " --imu-format tsv --timestamps " + (dir_ / "t.csv").string() +
                            " --time-offset -249999.97 --fit-time-offset 0 -o " + out.string());
  ASSERT_EQ(fixed.status, 0) << fixed.err;
  EXPECT_GT(std::abs(ReadCameraJson(out).fx - 230), 230 * 0.05) << fixed.out;
}

TEST_F(CalibrateCommand, BadInputIsOneErrorLine) {
  UNSHAKE_REQUIRE_DATA(world, "demo_images/astronaut.png");
  UNSHAKE_REQUIRE_DATA(log_path, "phone_gyro/gyro_train.txt");
  const std::string photos =
      RenderSeries(world, log_path, testing::CentredCamera(240, 180, 230), 3);
  const std::string imu = " --imu " + log_path.string() + " --imu-format tsv";
  const fs::path out = dir_ / "camera.json";
  auto write_times = [&](const std::string& name, const std::vector<double>& s) {
    std::ofstream f(dir_ / name);
    for (double v : s) f << std::to_string(v) << "\n";
    return (dir_ / name).string();
  };
  const std::string good = write_times("good.csv", camera_times_s_);
  ExpectError((dir_ / "missing.png").string() + " " + photos + imu + " --timestamps " + good +
                  " -o " + out.string(),
              "missing.png", out);
  const std::string two = write_times("two.csv", {camera_times_s_[0], camera_times_s_[1]});
  ExpectError(photos + imu + " --timestamps " + two + " -o " + out.string(), "2 times for 3 photos",
              out);
  const std::string late =
      write_times("late.csv", {camera_times_s_[0], camera_times_s_[1], camera_times_s_[0] + 1e4});
  ExpectError(photos + imu + " --timestamps " + late + " -o " + out.string(),
              "does not cover photo 2", out);
  // Featureless photos: nothing to match.
  std::string flat;
  for (int k = 0; k < 3; ++k) {
    const fs::path p = dir_ / ("flat" + std::to_string(k) + ".png");
    WriteImage(p, cv::Mat(180, 240, CV_32FC1, cv::Scalar(0.3)));
    flat += p.string() + " ";
  }
  ExpectError(flat + imu + " --timestamps " + good + " -o " + out.string(), "feature matches", out);
}

}  // namespace
}  // namespace unshake
