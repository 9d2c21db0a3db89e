// `unshake kernels --field` and `unshake deconvolve --kernel-field`, end to end on the demo: the
// field file restores as the photo pipeline does, and bad uses are refused with no output.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "demo_files.h"
#include "tool_run.h"
#include "unshake/image/image_io.h"
#include "unshake/image/metrics.h"

namespace unshake::e2e {
namespace {

namespace fs = std::filesystem;

class KernelFieldCommand : public ::testing::Test {
 protected:
  // One folder per test: ctest runs the tests of this file in parallel processes.
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("unshake_kernel_field_command_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::create_directories(dir_);
    const ToolRun sim =
        RunTool("simulate " + (DemoDir() / "coffee.png").string() + " -o " + Path("blurred.png") +
                " " + DemoMotion() + " --noise 0.002 --seed 1");
    ASSERT_EQ(sim.status, 0) << sim.err;
  }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

TEST_F(KernelFieldCommand, FieldFileRestoresAsThePhotoPipeline) {
  const ToolRun kernels = RunTool("kernels " + DemoMotion() + " --field " + Path("field.ukf"));
  ASSERT_EQ(kernels.status, 0) << kernels.err;
  const ToolRun deconv = RunTool("deconvolve " + Path("blurred.png") + " --kernel-field " +
                                 Path("field.ukf") + " --method gauss -o " + Path("deconv.png"));
  ASSERT_EQ(deconv.status, 0) << deconv.err;
  const ToolRun photo =
      RunTool("photo " + Path("blurred.png") + " " + DemoMotion() +
              " --method gauss --forward-model tiles --no-guard -o " + Path("photo.png"));
  ASSERT_EQ(photo.status, 0) << photo.err;
  const cv::Mat by_field = ReadImage(Path("deconv.png")), by_photo = ReadImage(Path("photo.png"));
  const cv::Mat blurred = ReadImage(Path("blurred.png"));
  // The same field and the same restore (the guard, which deconvolve does not run, off):
  // equal but for rounding (measured: identical files).
  EXPECT_GT(Psnr(by_photo, by_field), 60);
  EXPECT_LT(Psnr(by_photo, blurred), 40);  // and the restore did change the photo
}

TEST_F(KernelFieldCommand, TheDrawnGridIsFinerAndStillRestores) {
  ASSERT_EQ(RunTool("kernels " + DemoMotion() + " --field-grid kernels --field " +
                    Path("fine.ukf") + " --report " + Path("fine.json"))
                .status,
            0);
  ASSERT_EQ(RunTool("kernels " + DemoMotion() + " --field " + Path("coarse.ukf")).status, 0);
  const auto header = [](const std::string& path) {
    const std::string bytes = Slurp(path);
    return nlohmann::json::parse(bytes.substr(0, bytes.find('\n')));
  };
  const nlohmann::json fine = header(Path("fine.ukf")), coarse = header(Path("coarse.ukf"));
  const nlohmann::json report = nlohmann::json::parse(Slurp(Path("fine.json")));
  EXPECT_EQ(fine["tiles_x"], report["grid"][0]);
  EXPECT_EQ(fine["tiles_y"], report["grid"][1]);
  EXPECT_GT(fine["tiles_x"].get<int>(), coarse["tiles_x"].get<int>());  // demo: 22 and 18
  const ToolRun deconv = RunTool("deconvolve " + Path("blurred.png") + " --kernel-field " +
                                 Path("fine.ukf") + " --method gauss -o " + Path("fine.png"));
  ASSERT_EQ(deconv.status, 0) << deconv.err;
}

TEST_F(KernelFieldCommand, RefusesMisuseWithNoOutput) {
  ASSERT_EQ(RunTool("kernels " + DemoMotion() + " --field " + Path("f.ukf")).status, 0);
  const std::string out = Path("refused.png");
  // Both a kernel and a field.
  ToolRun r = RunTool("deconvolve " + Path("blurred.png") + " --kernel " + Path("f.ukf") +
                      " --kernel-field " + Path("f.ukf") + " -o " + out);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("one"), std::string::npos) << r.err;
  // A field for another image size.
  WriteImage(Path("small.png"), cv::Mat(40, 60, CV_32FC3, cv::Scalar::all(0.5)));
  r = RunTool("deconvolve " + Path("small.png") + " --kernel-field " + Path("f.ukf") + " -o " +
              out);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("is for 600x400"), std::string::npos) << r.err;
  // The output may not be the field file itself (an input).
  r = RunTool("deconvolve " + Path("blurred.png") + " --kernel-field " + Path("f.ukf") + " -o " +
              Path("f.ukf"));
  EXPECT_EQ(r.status, 2);
  EXPECT_FALSE(fs::exists(out));
  // kernels with nothing to write.
  r = RunTool("kernels " + DemoMotion());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--field"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace unshake::e2e
