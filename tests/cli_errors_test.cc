// Bad input through the command-line tool: one "unshake: error:" line naming the file or
// field, exit status 2, and no output file left behind.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "tool_run.h"
#include "unshake/testing/test_data.h"

namespace {

namespace fs = std::filesystem;

using unshake::e2e::RunTool;
using unshake::e2e::ToolRun;

int CountLines(const std::string& s) {
  return static_cast<int>(std::count(s.begin(), s.end(), '\n'));
}

class CliErrors : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("unshake_cli_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Expects exit 2, exactly one error line mentioning `needle`, and no file at `output`.
  void ExpectError(const std::string& args, const std::string& needle, const fs::path& output) {
    const ToolRun r = RunTool(args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_EQ(CountLines(r.err), 1) << r.err;
    EXPECT_EQ(r.err.rfind("unshake: error: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos)
        << "expected \"" << needle << "\" in: " << r.err;
    if (!output.empty()) {
      EXPECT_FALSE(fs::exists(output)) << output;
    }
    // No temporaries either.
    const fs::path folder =
        output.empty() || !fs::exists(output.parent_path()) ? dir_ : output.parent_path();
    for (const auto& e : fs::directory_iterator(folder)) {
      EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
    }
  }

  fs::path Write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p;
  }

  fs::path dir_;
};

TEST_F(CliErrors, HelpExitsZero) {
  EXPECT_EQ(RunTool("--help").status, 0);
  EXPECT_EQ(RunTool("photo --help").status, 0);
}

TEST_F(CliErrors, UnknownOptionAndCommand) {
  const std::string f = Write("x.png", "not an image").string();
  ExpectError("eval " + f + " " + f + " --frobnicate", "frobnicate", {});
  ExpectError("frobnicate", "frobnicate", {});
}

// A small valid set-up: a 64x48 photo, a 200 Hz log over 1 s, a camera.
class CliPhotoErrors : public CliErrors {
 protected:
  void SetUp() override {
    CliErrors::SetUp();
    std::string log = "t,gx,gy,gz\n";
    for (int i = 0; i <= 200; ++i) log += std::to_string(10.0 + i * 0.005) + ",0.1,0.2,0.05\n";
    imu_ = Write("imu.csv", log).string();
    camera_ = Write("camera.json", R"({"width": 64, "height": 48, "fx": 60})").string();
    photo_ = (dir_ / "photo.png").string();
    // A real PNG, made with the tool's own writer through `simulate` of a generated image.
    std::ofstream pgm(dir_ / "sharp.pgm");
    pgm << "P2 64 48 255\n";
    for (int i = 0; i < 64 * 48; ++i) pgm << (i * 37 % 256) << " ";
    pgm.close();
    const ToolRun r =
        RunTool("simulate " + (dir_ / "sharp.pgm").string() + " -o " + photo_ + Motion());
    ASSERT_EQ(r.status, 0) << r.err;
  }
  std::string Motion(const std::string& start = "10.2", const std::string& imu = "") const {
    return " --imu " + (imu.empty() ? imu_ : imu) + " --camera " + camera_ + " --exposure-start " +
           start + " --exposure 0.05";
  }
  std::string imu_, camera_, photo_;
};

TEST_F(CliPhotoErrors, TheValidSetUpWorks) {
  const fs::path out = dir_ / "out.png";
  const ToolRun r = RunTool("photo " + photo_ + " -o " + out.string() + Motion());
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(out));
}

// Calibrating the rotation centre reports what it found (r/Z, whether it changed the kernels
// enough to apply) and still deblurs the photo.
TEST_F(CliPhotoErrors, RotationCentreCalibrationIsReported) {
  const fs::path out = dir_ / "out.png", report = dir_ / "report.json";
  const ToolRun r = RunTool("photo " + photo_ + " -o " + out.string() + Motion() +
                            " --calibrate time-offset,rotation-centre --report " + report.string());
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(out));
  const std::string json = unshake::e2e::Slurp(report);
  EXPECT_NE(json.find("\"rotation_centre\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"pivot_over_depth\""), std::string::npos) << json;
}

TEST_F(CliPhotoErrors, MissingInputFile) {
  const fs::path out = dir_ / "out.png";
  ExpectError("photo " + (dir_ / "nope.png").string() + " -o " + out.string() + Motion(),
              "nope.png", out);
}

TEST_F(CliPhotoErrors, LogDoesNotCoverTheExposure) {
  const fs::path out = dir_ / "out.png";
  ExpectError("photo " + photo_ + " -o " + out.string() + Motion("10.99"), "outside the log", out);
  ExpectError("photo " + photo_ + " -o " + out.string() + Motion("9.0"), "imu.csv", out);
}

TEST_F(CliPhotoErrors, NanInTheLogNamesFileAndLine) {
  std::string log = "t,gx,gy,gz\n";
  for (int i = 0; i <= 200; ++i)
    log += std::to_string(10.0 + i * 0.005) + (i == 7 ? ",nan,0,0\n" : ",0.1,0.2,0.05\n");
  const std::string bad = Write("nan.csv", log).string();
  const fs::path out = dir_ / "out.png";
  ExpectError("photo " + photo_ + " -o " + out.string() + Motion("10.2", bad), "nan.csv:9", out);
}

TEST_F(CliPhotoErrors, TimestampsThatGoBackNameTheLine) {
  const std::string bad =
      Write("back.csv", "10.0,0,0,0\n10.1,0,0,0\n10.05,0,0,0\n10.2,0,0,0\n").string();
  const fs::path out = dir_ / "out.png";
  ExpectError("photo " + photo_ + " -o " + out.string() + Motion("10.0", bad), "back.csv:3", out);
}

TEST_F(CliPhotoErrors, WrongPhotoSize) {
  camera_ = Write("camera43.json", R"({"width": 64, "height": 64, "fx": 60})").string();
  const fs::path out = dir_ / "out.png";
  ExpectError("photo " + photo_ + " -o " + out.string() + Motion(), "64x48", out);
}

TEST_F(CliPhotoErrors, BadCameraFieldIsNamed) {
  camera_ =
      Write("refl.json",
            R"({"width": 64, "height": 48, "fx": 60, "imu_to_camera": [[0,1,0],[1,0,0],[0,0,1]]})")
          .string();
  const fs::path out = dir_ / "out.png";
  ExpectError("photo " + photo_ + " -o " + out.string() + Motion(), "imu_to_camera", out);
  camera_ = Write("nofx.json", R"({"width": 64, "height": 48})").string();
  ExpectError("photo " + photo_ + " -o " + out.string() + Motion(), "fx", out);
}

TEST_F(CliPhotoErrors, NeverOverwritesTheInput) {
  const auto before = fs::file_size(photo_);
  ExpectError("photo " + photo_ + " -o " + photo_ + Motion(), "overwrite the input", {});
  EXPECT_EQ(fs::file_size(photo_), before);
}

TEST_F(CliPhotoErrors, OutputFolderMustExist) {
  const fs::path out = dir_ / "no_such_dir" / "out.png";
  ExpectError("photo " + photo_ + " -o " + out.string() + Motion(), "folder does not exist", out);
}

TEST_F(CliPhotoErrors, EvenKernelIsRejected) {
  const std::string kernel = Write("even.csv", "0.25,0.25\n0.25,0.25\n").string();
  const fs::path out = dir_ / "out.png";
  ExpectError("deconvolve " + photo_ + " --kernel " + kernel + " -o " + out.string(), "odd", out);
}

TEST_F(CliPhotoErrors, GyroBiasNeedsThreeNumbers) {
  const fs::path out = dir_ / "out.png";
  ExpectError("photo " + photo_ + " -o " + out.string() + Motion() + " --gyro-bias 0.1,0",
              "gyro-bias", out);
  const ToolRun ok =
      RunTool("photo " + photo_ + " -o " + out.string() + Motion() + " --gyro-bias 0.01,0,-0.02");
  EXPECT_EQ(ok.status, 0) << ok.err;
}

TEST_F(CliPhotoErrors, UnknownMethodIsRejected) {
  const fs::path out = dir_ / "out.png";
  ExpectError("photo " + photo_ + " -o " + out.string() + Motion() + " --method magic", "magic",
              out);
}

// docs/translation.md: depth and translation source come together, and bad ones are named.
TEST_F(CliPhotoErrors, TranslationOptionsAreCheckedTogether) {
  const fs::path out = dir_ / "k.png";
  const std::string kernels = "kernels -o " + out.string() + Motion();
  ExpectError(kernels + " --depth 0.3", "source of translation", out);
  ExpectError(kernels + " --rotation-centre -0.02,0,-0.2", "scene depth", out);
  ExpectError(kernels + " --translation accel", "scene depth", out);
  const std::string grid = Write("depth.csv", "0.3,0.4\n0.5\n").string();
  ExpectError(kernels + " --depth 0.3 --depth-grid " + grid + " --translation none", "not both",
              out);
  ExpectError(kernels + " --depth-grid " + grid + " --translation none", "depth.csv:2", out);
  ExpectError(kernels + " --depth 0 --translation none", "--depth", out);
  ExpectError(kernels + " --depth 0.3 --translation warp", "warp", out);
  ExpectError(kernels + " --depth 0.3 --translation accel", "accelerometer", out);
  ExpectError(kernels + " --depth 0.3 --translation accel --rotation-centre=0,0,-0.2",
              "--rotation-centre", out);
  // A valid near scene changes the kernels; a far one (no depth) is the rotation-only field.
  const fs::path far = dir_ / "far.png", near = dir_ / "near.png";
  ASSERT_EQ(RunTool("kernels -o " + far.string() + Motion()).status, 0);
  const ToolRun r = RunTool("kernels -o " + near.string() + Motion() +
                            " --depth 0.05 --rotation-centre=0,0.05,-0.25");
  ASSERT_EQ(r.status, 0) << r.err;
  std::ifstream a(far, std::ios::binary), b(near, std::ios::binary);
  const std::string fa((std::istreambuf_iterator<char>(a)), std::istreambuf_iterator<char>());
  const std::string fb((std::istreambuf_iterator<char>(b)), std::istreambuf_iterator<char>());
  EXPECT_NE(fa, fb);
}

}  // namespace
