// Every way of giving the same motion and timing gives the same kernels (`kernels --report`
// tiles): a plain CSV with flags against a EuRoC CSV, a .gcsv (accelerometer in g, its own
// readout), a frame-times file, an exposure fraction, a GoPro file renamed .LRV; time values
// outside the log are one error line; --version and --progress json.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "tool_run.h"
#include "unshake/testing/test_data.h"

namespace {

namespace fs = std::filesystem;
using unshake::e2e::RunTool;
using unshake::e2e::Slurp;
using unshake::e2e::ToolRun;

constexpr double kT0 = 10.0;     // the log's first sample, s
constexpr double kRateHz = 200;  // and its rate
constexpr int kSamples = 201;

// A wobbling rotation, so that tiles differ and a wrong unit or time shows.
double Gyro(int axis, double t) { return 0.3 * std::sin(7 * t + axis) + 0.1 * axis; }

class LogFormats : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("unshake_formats_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    camera_ = Write("camera.json", R"({"width": 64, "height": 48, "fx": 60})");
    std::ostringstream csv;
    csv.precision(17);
    csv << "t,gx,gy,gz\n";
    for (int i = 0; i < kSamples; ++i) {
      const double t = kT0 + i / kRateHz;
      csv << t << "," << Gyro(0, t) << "," << Gyro(1, t) << "," << Gyro(2, t) << "\n";
    }
    plain_ = Write("imu.csv", csv.str());
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return (dir_ / name).string();
  }

  // The tiles of `kernels --report` for these options; fails the test on an error.
  nlohmann::json Tiles(const std::string& options) {
    const std::string report = (dir_ / "report.json").string();
    const ToolRun r = RunTool("kernels -o " + (dir_ / "k.png").string() + " --report " + report +
                              " --camera " + camera_ + " " + options);
    EXPECT_EQ(r.status, 0) << options << "\n" << r.err;
    if (r.status != 0) return {};
    return nlohmann::json::parse(Slurp(report))["tiles"];
  }
  nlohmann::json Timing() { return nlohmann::json::parse(Slurp(dir_ / "report.json"))["timing"]; }

  fs::path dir_;
  std::string camera_, plain_;
};

TEST_F(LogFormats, EuRoCCsvGivesThePlainCsvsKernels) {
  std::ostringstream euroc;
  euroc.precision(17);
  euroc << "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
           "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n";
  for (int i = 0; i < kSamples; ++i) {
    const double t = kT0 + i / kRateHz;
    euroc << static_cast<long long>(std::llround(t * 1e9)) << "," << Gyro(0, t) << "," << Gyro(1, t)
          << "," << Gyro(2, t) << ",0,9.81,0\n";
  }
  const std::string imu = Write("data.csv", euroc.str());
  const auto expected = Tiles("--imu " + plain_ + " --exposure-start 10.3 --exposure 0.05");
  ASSERT_FALSE(expected.empty());
  EXPECT_EQ(Tiles("--imu " + imu + " --exposure-start 10.3 --exposure 0.05"), expected);
  // The same with the exposure as a fraction.
  EXPECT_EQ(Tiles("--imu " + plain_ + " --exposure-start 10.3 --exposure 1/20"), expected);
}

TEST_F(LogFormats, GcsvInGWithItsOwnReadoutGivesThePlainCsvWithReadout) {
  // Raw counts: t in ms (tscale left to its default, 0.001), gyro in 1e-4 rad/s, accel in g.
  std::ostringstream gcsv;
  gcsv.precision(17);
  gcsv << "GYROFLOW IMU LOG\nversion,1.3\nid,test\norientation,XYZ\nframe_readout_time,12.5\n"
          "gscale,0.0001\nascale,0.001\nt,gx,gy,gz,ax,ay,az\n";
  for (int i = 0; i < kSamples; ++i) {
    const double t = kT0 + i / kRateHz;
    gcsv << std::llround(t * 1000) << "," << Gyro(0, t) * 1e4 << "," << Gyro(1, t) * 1e4 << ","
         << Gyro(2, t) * 1e4 << ",0,1000,0\n";
  }
  const std::string imu = Write("clip.gcsv", gcsv.str());
  const auto expected =
      Tiles("--imu " + plain_ + " --exposure-start 10.3 --exposure 0.05 --readout 0.0125");
  const auto without_readout = Tiles("--imu " + plain_ + " --exposure-start 10.3 --exposure 0.05");
  ASSERT_FALSE(expected.empty());
  EXPECT_NE(expected, without_readout);  // the readout matters here
  EXPECT_EQ(Tiles("--imu " + imu + " --exposure-start 10.3 --exposure 0.05"), expected);
  EXPECT_EQ(Timing()["readout_source"], "IMU log frame_readout_time");
  EXPECT_EQ(Tiles("--imu " + plain_ + " --exposure-start 10.3 --exposure 1/20 --readout 1/80"),
            expected);
  // The flag overrides the log's readout.
  EXPECT_EQ(Tiles("--imu " + imu + " --exposure-start 10.3 --exposure 0.05 --readout 0"),
            without_readout);
}

TEST_F(LogFormats, FrameTimesGiveTheFlagsKernels) {
  const std::string ours =
      Write("times.csv", "frame,exposure_start_s,exposure_s\n0,10.1,0.04\n1,10.3,0.05\n");
  const std::string deepgyro = Write("images.txt", "10100000000 40000000\n10300000000 50000000\n");
  const auto expected = Tiles("--imu " + plain_ + " --exposure-start 10.3 --exposure 0.05");
  ASSERT_FALSE(expected.empty());
  EXPECT_EQ(Tiles("--imu " + plain_ + " --frame-times " + ours + " --frame 1"), expected);
  EXPECT_EQ(Timing()["exposure_start_source"], ours + " frame 1");
  EXPECT_EQ(Tiles("--imu " + plain_ + " --frame-times " + deepgyro + " --frame 1"), expected);
  // A flag overrides the file, value by value.
  EXPECT_EQ(Tiles("--imu " + plain_ + " --frame-times " + ours +
                  " --frame 0 --exposure-start 10.3"
                  " --exposure 0.05"),
            expected);
  EXPECT_EQ(Timing()["exposure_source"], "--exposure");
}

TEST_F(LogFormats, TimesOutsideTheLogAreOneErrorLine) {
  const std::string out = (dir_ / "k.png").string();
  const ToolRun typo = RunTool("kernels -o " + out + " --camera " + camera_ + " --imu " + plain_ +
                               " --exposure-start 10300000000 --exposure 0.05");
  EXPECT_EQ(typo.status, 2) << typo.err;
  EXPECT_EQ(std::count(typo.err.begin(), typo.err.end(), '\n'), 1) << typo.err;
  EXPECT_NE(typo.err.find("the log covers 10.000-11.000 s"), std::string::npos) << typo.err;
  EXPECT_NE(typo.err.find("did you mean 10.3 (nanoseconds?)"), std::string::npos) << typo.err;
  EXPECT_FALSE(fs::exists(out));
  for (const char* bad :
       {"--exposure-start 1e300 --exposure 0.05", "--exposure-start nan --exposure 0.05",
        "--exposure-start 10.3 --exposure 1e300", "--exposure-start 10.3 --exposure 1/0",
        "--exposure-start 10.3 --exposure 0.05 --time-offset 1e20",
        "--exposure-start 10.3 --exposure 0.05 --readout 1e300", "--frame 1 --exposure 0.05"}) {
    const ToolRun r =
        RunTool("kernels -o " + out + " --camera " + camera_ + " --imu " + plain_ + " " + bad);
    EXPECT_EQ(r.status, 2) << bad << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(r.err.rfind("unshake: error: ", 0), 0u) << r.err;
  }
}

TEST_F(LogFormats, UnknownBinaryLogNamesTheKnownFormats) {
  const std::string imu = Write("photo.jpg", std::string("\xff\xd8\xff\xe0\0\x10JFIF\0", 11));
  const ToolRun r = RunTool("kernels -o " + (dir_ / "k.png").string() + " --camera " + camera_ +
                            " --imu " + imu + " --exposure-start 10.3 --exposure 0.05");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("known: CSV"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

TEST_F(LogFormats, GoProFileRenamedLrvGivesTheMp4sKernels) {
  UNSHAKE_REQUIRE_DATA(mp4, "gopro_gpmf/karma.mp4");
  const fs::path lrv = dir_ / "GL010001.LRV";
  fs::copy_file(mp4, lrv);
  const std::string timing = " --exposure-start 5.0 --exposure 1/200";
  const auto expected = Tiles("--imu " + mp4.string() + timing);
  ASSERT_FALSE(expected.empty());
  EXPECT_EQ(Tiles("--imu " + lrv.string() + timing), expected);
}

TEST(CliConventions, VersionIsTheProjectsVersion) {
  const ToolRun r = RunTool("--version");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out, "unshake " UNSHAKE_VERSION "\n");
}

TEST_F(LogFormats, ProgressJsonIsOneObjectALineOnStdout) {
  // A photo to deblur: the simulate of a generated image.
  std::ofstream pgm(dir_ / "sharp.pgm");
  pgm << "P2 64 48 255\n";
  for (int i = 0; i < 64 * 48; ++i) pgm << (i * 37 % 256) << " ";
  pgm.close();
  const std::string motion =
      " --imu " + plain_ + " --camera " + camera_ + " --exposure-start 10.3 --exposure 0.05";
  const std::string photo = (dir_ / "photo.png").string();
  ASSERT_EQ(RunTool("simulate " + (dir_ / "sharp.pgm").string() + " -o " + photo + motion).status,
            0);
  const ToolRun r = RunTool("photo " + photo + " -o " + (dir_ / "out.png").string() + motion +
                            " --no-guard --progress json");
  ASSERT_EQ(r.status, 0) << r.err;
  std::istringstream lines(r.out);
  int count = 0;
  for (std::string line; std::getline(lines, line); ++count) {
    const nlohmann::json j = nlohmann::json::parse(line);  // throws (fails) on anything else
    EXPECT_TRUE(j["stage"].is_string()) << line;
    EXPECT_GE(j["fraction"].get<double>(), 0) << line;
    EXPECT_LE(j["fraction"].get<double>(), 1) << line;
  }
  EXPECT_GT(count, 0);
  EXPECT_EQ(r.err.find('\r'), std::string::npos);  // nothing drawn for a terminal
  const ToolRun never = RunTool("photo " + photo + " -o " + (dir_ / "out2.png").string() + motion +
                                " --no-guard --progress never");
  EXPECT_EQ(never.status, 0) << never.err;
  EXPECT_EQ(never.out, "");
}

// The real DeepGyro capture: its images.txt and EXIF give the kernels of the flags, and the
// nanosecond typo is one error line.
TEST(DeepGyroTiming, ImagesTxtExifAndTheNanosecondTypo) {
  UNSHAKE_REQUIRE_DATA(d, "deepgyro/raw_shield_tablet");
  const fs::path dir = fs::temp_directory_path() / ("unshake_dg_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  // calibration.txt's K and readout; the axes and offset of docs/photo.md.
  const std::string camera = (dir / "camera.json").string();
  std::ofstream(camera) << R"({"width":1920,"height":1080,"fx":1558.6899,"cx":939.6533,)"
                        << R"("cy":518.4131,"readout_s":0.0244944,)"
                        << R"("imu_to_camera":[[0,-1,0],[-1,0,0],[0,0,-1]],)"
                        << R"("time_offset_s":0.017552017})";
  const std::string base = "kernels -o " + (dir / "k.png").string() + " --report " +
                           (dir / "r.json").string() + " --camera " + camera + " --imu " +
                           (d / "imu/imu.txt").string();
  auto tiles = [&](const std::string& options) {
    const ToolRun r = RunTool(base + options);
    EXPECT_EQ(r.status, 0) << options << "\n" << r.err;
    return r.status == 0 ? nlohmann::json::parse(Slurp(dir / "r.json"))["tiles"] : nlohmann::json();
  };
  const auto expected = tiles(" --exposure-start 767.767659 --exposure 0.02");
  ASSERT_FALSE(expected.empty());
  EXPECT_EQ(tiles(" --frame-times " + (d / "images/images.txt").string() + " --frame 2"), expected);
  EXPECT_EQ(tiles(" --exposure-start 767.767659 --photo " + (d / "images/0003.jpg").string()),
            expected);
  EXPECT_EQ(nlohmann::json::parse(Slurp(dir / "r.json"))["timing"]["exposure_source"],
            "EXIF ExposureTime");
  const fs::path out = dir / "out.png";
  for (const std::string& command :
       {"photo " + (d / "images/0003.jpg").string() + " -o " + out.string(),
        "simulate " + (d / "images/0003.jpg").string() + " -o " + out.string() + " --exposure 0.02",
        "kernels -o " + out.string() + " --exposure 0.02"}) {
    const ToolRun r = RunTool(command + " --camera " + camera + " --imu " +
                              (d / "imu/imu.txt").string() + " --exposure-start 767767659000");
    EXPECT_EQ(r.status, 2) << command << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find("did you mean 767.767659 (nanoseconds?)"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
  }
  fs::remove_all(dir);
}

}  // namespace
