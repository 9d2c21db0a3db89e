// The robot side-camera commands end to end: `unshake sequence` on simulated frames of a real
// text wall (written as 8-bit PNGs, as a camera would), and `unshake codes`.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "tool_run.h"
#include "unshake/image/image_io.h"
#include "unshake/image/metrics.h"
#include "unshake/sim/wall_sequence.h"
#include "unshake/testing/test_data.h"

namespace unshake {
namespace {

namespace fs = std::filesystem;

using e2e::RunTool;
using e2e::ToolRun;

class RobotSequence : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("unshake_robot_dir_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "in");
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Writes a coded or plain sequence of text_02 as PNGs; returns the frame paths.
  std::vector<std::string> WriteFrames(const fs::path& wall_path, bool coded) {
    WallSequenceOptions o;
    o.frame_width = 320;
    o.frame_height = 240;
    o.wall_scale = 1.5;
    o.frames = 4;
    o.frame_interval_s = 1.0 / 60;
    o.velocity_px_s = {900, 0};
    o.shutter = coded ? ShutterTimeline::Coded(RaskarCode(), 1'000'000)
                      : ShutterTimeline::Plain(26'000'000);
    seq_ = SimulateWallSequence(ReadImage(wall_path), o);
    std::vector<std::string> paths;
    for (std::size_t k = 0; k < seq_.blurred.size(); ++k) {
      const fs::path p = dir_ / "in" / ("frame_" + std::to_string(k) + ".png");
      WriteImage(p, seq_.blurred[k]);
      paths.push_back(p.string());
    }
    return paths;
  }

  static std::string Join(const std::vector<std::string>& v) {
    std::string s;
    for (const auto& x : v) s += " " + x;
    return s;
  }

  fs::path dir_;
  WallSequence seq_;
};

TEST_F(RobotSequence, CodedSequenceIsDeblurredWithAReport) {
  UNSHAKE_REQUIRE_DATA(wall, "lai2016/sharp_text/text_02.png");
  const auto frames = WriteFrames(wall, true);
  const ToolRun r = RunTool("sequence" + Join(frames) + " -o " + (dir_ / "out").string() +
                            " --frame-interval 0.0166667 --code raskar --chop 0.001");
  ASSERT_EQ(r.status, 0) << r.err;
  std::ifstream in(dir_ / "out" / "sequence_report.json");
  const nlohmann::json report = nlohmann::json::parse(in);
  EXPECT_NEAR(report["velocity_px_s"][0].get<double>(), 900, 9);
  EXPECT_NEAR(report["kernel"]["blur_length_px"].get<double>(), 46.8, 0.5);
  EXPECT_EQ(report["shutter"]["code"], RaskarCode().ToString());
  double blurred = 0, deblurred = 0;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const fs::path out = dir_ / "out" / fs::path(frames[k]).filename();
    ASSERT_TRUE(fs::exists(out)) << out;
    blurred += Psnr(ReadImage(frames[k]), seq_.sharp[k]) / frames.size();
    deblurred += Psnr(ReadImage(out), seq_.sharp[k]) / frames.size();
  }
  EXPECT_GT(deblurred, blurred + 5);
}

TEST_F(RobotSequence, PlainExposureAndErrors) {
  UNSHAKE_REQUIRE_DATA(wall, "lai2016/sharp_text/text_02.png");
  const auto frames = WriteFrames(wall, false);
  const std::string out = (dir_ / "out").string();
  EXPECT_EQ(RunTool("sequence" + Join(frames) + " -o " + out +
                    " --frame-interval 0.0166667 --exposure 0.026")
                .status,
            0);
  // Writing into the inputs' folder would overwrite them: refused, nothing touched.
  const auto before = fs::last_write_time(frames[0]);
  ToolRun r = RunTool("sequence" + Join(frames) + " -o " + (dir_ / "in").string() +
                      " --frame-interval 0.0166667 --exposure 0.026");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err.rfind("unshake: error: ", 0), 0u) << r.err;
  EXPECT_EQ(fs::last_write_time(frames[0]), before);
  EXPECT_FALSE(fs::exists(dir_ / "in" / "sequence_report.json"));
  // No shutter timing, both timings, a bad code, a bad yaw: one error line each, no output.
  for (const std::string& bad :
       {std::string(" --frame-interval 0.01"),
        std::string(" --frame-interval 0.01 --exposure 0.01 --code 101 --chop 0.001"),
        std::string(" --frame-interval 0.01 --code 10a1 --chop 0.001"),
        std::string(" --frame-interval 0.01 --code 000 --chop 0.001"),
        std::string(" --frame-interval 0.01 --exposure 0.01 --yaw sideways"),
        std::string(" --frame-interval -1 --exposure 0.01")}) {
    r = RunTool("sequence" + Join(frames) + " -o " + (dir_ / "bad").string() + bad);
    EXPECT_EQ(r.status, 2) << bad;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "bad")) << bad;
  }
}

TEST(RobotCodes, ListsAndScoresCodes) {
  UNSHAKE_REQUIRE_DATA(lib, "flutter_codes");
  const ToolRun r = RunTool("codes --library " + lib.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("raskar2006"), std::string::npos);
  EXPECT_NE(r.out.find(RaskarCode().ToString()), std::string::npos);
  EXPECT_NE(r.out.find("0.0520"), std::string::npos) << r.out;  // Raskar's min |DFT| at 468
  const ToolRun s = RunTool("codes --search 16 --open 8 --restarts 2");
  EXPECT_EQ(s.status, 0) << s.err;
  EXPECT_NE(s.out.find("search_n16_k8"), std::string::npos);
}

}  // namespace
}  // namespace unshake
