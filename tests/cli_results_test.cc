// Command-line runs checked for their results, not just exit codes: `deconvolve` with a known
// kernel and `eval` measuring it; `photo` on the conventions' photo (blurred by an implementation
// independent of the project, ../shared/data/conventions/README.md) and on the demo, with its
// options; `kernels` and `simulate` options. The margins below the measured levels are stated.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "demo_files.h"
#include "tool_run.h"
#include "unshake/image/image_io.h"
#include "unshake/image/metrics.h"
#include "unshake/testing/test_data.h"

namespace unshake::e2e {
namespace {

namespace fs = std::filesystem;

class CliResults : public ::testing::Test {
 protected:
  // One folder per test: ctest runs the tests of this file in parallel processes.
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("unshake_cli_results_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }

  // `unshake eval REFERENCE IMAGES...`: each image's PSNR (dB), in order.
  std::vector<double> EvalPsnr(const std::string& reference, const std::vector<std::string>& images,
                               int border = 0) {
    std::string args = "eval " + reference;
    for (const std::string& i : images) args += " " + i;
    const ToolRun r = RunTool(args + " --border " + std::to_string(border));
    EXPECT_EQ(r.status, 0) << r.err;
    std::vector<double> psnr;
    if (r.status != 0) return psnr;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    for (const auto& i : j["images"]) psnr.push_back(i["psnr_db"].get<double>());
    return psnr;
  }

  // The demo photo blurred by the demo's motion, as the demo does (demo/run.sh).
  std::string DemoBlurred() {
    const std::string out = Path("demo_blurred.png");
    const ToolRun sim = RunTool("simulate " + (DemoDir() / "coffee.png").string() + " -o " + out +
                                " " + DemoMotion() + " --noise 0.002 --seed 1");
    EXPECT_EQ(sim.status, 0) << sim.err;
    return out;
  }

  fs::path dir_;
};

nlohmann::json ReadJson(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

// A 17 px motion blur at 30°, written as the CSV `deconvolve --kernel` reads (rows of values).
cv::Mat WriteLineKernel(const std::string& path) {
  constexpr int kSize = 17;
  cv::Mat k = cv::Mat::zeros(kSize, kSize, CV_32F);
  const double c = kSize / 2, angle = M_PI / 6;
  for (int i = 0; i < 4 * kSize; ++i) {
    const double t = (i / (4.0 * kSize) - 0.5) * (kSize - 1);
    k.at<float>(static_cast<int>(std::lround(c + t * std::sin(angle))),
                static_cast<int>(std::lround(c + t * std::cos(angle)))) += 1;
  }
  k /= cv::sum(k)[0];
  std::ofstream out(path);
  for (int y = 0; y < k.rows; ++y) {
    for (int x = 0; x < k.cols; ++x) out << (x ? "," : "") << k.at<float>(y, x);
    out << "\n";
  }
  return k;
}

// `deconvolve` restores a photo blurred (here, in linear light, by OpenCV) with a kernel it is
// given, and `eval` measures the gain. eval's numbers are checked against the metric itself.
TEST_F(CliResults, DeconvolveWithTheKnownKernelAndEvalMeasuresIt) {
  const std::string sharp = (DemoDir() / "coffee.png").string();
  const cv::Mat kernel = WriteLineKernel(Path("k.csv"));
  cv::Mat blurred;
  cv::filter2D(ReadImage(sharp), blurred, -1, kernel, {-1, -1}, 0, cv::BORDER_REFLECT);
  WriteImage(Path("blurred.png"), blurred);
  const ToolRun r = RunTool("deconvolve " + Path("blurred.png") + " --kernel " + Path("k.csv") +
                            " --summary -o " + Path("restored.png"));
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json summary = nlohmann::json::parse(r.out);
  EXPECT_EQ(summary["method"], "hl") << r.out;  // auto's choice at 0.24 MP

  constexpr int kBorder = 16;
  const std::vector<double> psnr =
      EvalPsnr(sharp, {Path("blurred.png"), Path("restored.png")}, kBorder);
  ASSERT_EQ(psnr.size(), 2u);
  // eval measures the stored (sRGB) code values.
  EXPECT_NEAR(psnr[1], Psnr(ReadImage(sharp, true), ReadImage(Path("restored.png"), true), kBorder),
              1e-9);
  // Measured: +6.30 dB; asserted with 0.5 dB to spare.
  EXPECT_GT(psnr[1] - psnr[0], 5.8);
}

// The conventions' photo, blurred by an independent implementation of DESIGN.md's physics (a
// quarter turn between IMU and camera, a 30 ms offset, a 20 ms rolling shutter): `photo` with
// the stated log, camera and exposure restores it, so our reading of the conventions matches.
TEST_F(CliResults, PhotoRestoresThePhotoBlurredByAnIndependentImplementation) {
  UNSHAKE_REQUIRE_DATA(dir, "conventions/blurred.png");
  const fs::path c = dir.parent_path();
  const std::string motion = " --imu " + (c / "imu.csv").string() + " --camera " +
                             (c / "camera.json").string() +
                             " --exposure-start 70 --exposure 0.05";  // exposure.json
  const ToolRun r = RunTool("photo " + dir.string() + motion + " -o " + Path("out.png") +
                            " --report " + Path("report.json"));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(ReadJson(Path("report.json"))["guard"]["decision"], "deblurred");
  const std::vector<double> psnr =
      EvalPsnr((c / "sharp.png").string(), {dir.string(), Path("out.png")});
  ASSERT_EQ(psnr.size(), 2u);
  // Measured: 24.29 -> 31.53 dB (+7.24); asserted with 0.5 dB to spare.
  EXPECT_GT(psnr[1] - psnr[0], 6.7);

  // The field `kernels --field` writes, through `deconvolve --kernel-field`: the same kind of
  // gain (measured +5.82 dB with gauss; 0.5 dB to spare).
  ASSERT_EQ(RunTool("kernels" + motion + " --field " + Path("field.ukf")).status, 0);
  const ToolRun d = RunTool("deconvolve " + dir.string() + " --kernel-field " + Path("field.ukf") +
                            " --method gauss -o " + Path("deconv.png"));
  ASSERT_EQ(d.status, 0) << d.err;
  const std::vector<double> by_field = EvalPsnr((c / "sharp.png").string(), {Path("deconv.png")});
  ASSERT_EQ(by_field.size(), 1u);
  EXPECT_GT(by_field[0] - psnr[0], 5.3);
}

// `photo` on the demo: the default restore's quality, and what each option changes.
TEST_F(CliResults, PhotoQualityAndItsOptions) {
  const std::string blurred = DemoBlurred();
  const std::string sharp = (DemoDir() / "coffee.png").string();
  const ToolRun plain = RunTool("photo " + blurred + " " + DemoMotion() + " -o " +
                                Path("plain.png") + " --report " + Path("plain.json"));
  ASSERT_EQ(plain.status, 0) << plain.err;
  const ToolRun opts =
      RunTool("photo " + blurred + " " + DemoMotion() + " -o " + Path("opts.png") + " --report " +
              Path("opts.json") + " --method gauss --forward-model tiles --noise 0.004 --no-guard" +
              " --no-faces --compare " + Path("compare.png") + " --kernels " + Path("kernels.png"));
  ASSERT_EQ(opts.status, 0) << opts.err;
  const std::vector<double> psnr = EvalPsnr(sharp, {blurred, Path("plain.png"), Path("opts.png")});
  ASSERT_EQ(psnr.size(), 3u);
  // Measured: 22.17 dB blurred, 28.97 (+6.80) by default (hl), 24.40 (+2.23) with gauss at a
  // stated noise twice the real one (more regularization); 0.5 dB to spare.
  EXPECT_GT(psnr[1] - psnr[0], 6.3);
  EXPECT_GT(psnr[2] - psnr[0], 1.7);
  EXPECT_GT(psnr[1], psnr[2] + 3.5);

  const nlohmann::json p = ReadJson(Path("plain.json")), o = ReadJson(Path("opts.json"));
  EXPECT_EQ(p["method"], "hl");
  EXPECT_EQ(o["method"], "gauss");
  EXPECT_EQ(o["parameters"]["noise_sigma"].get<double>(), 0.004);
  EXPECT_NEAR(p["parameters"]["noise_sigma"].get<double>(), 0.002, 0.0005);  // estimated
  EXPECT_EQ(p["guard"]["decision"], "deblurred");
  EXPECT_TRUE(p["guard"]["log_consistency"]["measured"].get<bool>());
  EXPECT_EQ(o["guard"]["reason"], "the guard is off");
  EXPECT_FALSE(o["guard"]["log_consistency"]["measured"].get<bool>());
  EXPECT_TRUE(p.contains("faces"));
  EXPECT_FALSE(o.contains("faces"));  // --no-faces
  // --compare: blurred | deblurred | kernels side by side; --kernels: the field over the photo.
  const cv::Mat compare = ReadImage(Path("compare.png")), kernels = ReadImage(Path("kernels.png"));
  EXPECT_EQ(compare.rows, 400);
  EXPECT_GE(compare.cols, 3 * 600);
  EXPECT_EQ(kernels.size(), cv::Size(600, 400));
  // The compare picture's middle panel (past the first and its separator) is the restored photo.
  const cv::Mat middle = compare(cv::Rect(600 + (compare.cols - 3 * 600) / 2, 0, 600, 400));
  EXPECT_GT(Psnr(ReadImage(Path("opts.png")), middle), 40);
  EXPECT_LT(Psnr(ReadImage(blurred), middle), 30);
}

// docs/guard.md's example: the demo's log is ~1 s long, so a photo at 0.75 s has few other
// moments to compare and its near offsets are most of the costs. The near rule's allowance
// comes from the other moments alone: the right time deblurs (measured +6.39 dB; with the
// median over all costs the rule refused it, because -10 ms scored 0.014 lower), and the
// log given at 0.2 s keeps the input.
TEST_F(CliResults, AShortLogsRightMomentDeblursAndItsWrongMomentKeepsTheInput) {
  const std::string d = DemoDir().string();
  const std::string log =
      " --imu " + d + "/hero6.raw --camera " + d + "/camera.json --exposure 0.1";
  const std::string sharp = d + "/coffee.png", blurred = Path("b.png");
  ASSERT_EQ(RunTool("simulate " + sharp + " -o " + blurred + log +
                    " --exposure-start 0.75 --noise 0.002 --seed 1")
                .status,
            0);
  const ToolRun right = RunTool("photo " + blurred + log + " --exposure-start 0.75 -o " +
                                Path("right.png") + " --report " + Path("right.json"));
  ASSERT_EQ(right.status, 0) << right.err;
  const ToolRun wrong = RunTool("photo " + blurred + log + " --exposure-start 0.2 -o " +
                                Path("wrong.png") + " --report " + Path("wrong.json"));
  ASSERT_EQ(wrong.status, 0) << wrong.err;
  EXPECT_EQ(ReadJson(Path("right.json"))["guard"]["decision"], "deblurred");
  EXPECT_EQ(ReadJson(Path("wrong.json"))["guard"]["decision"], "kept-input");
  const std::vector<double> psnr = EvalPsnr(sharp, {blurred, Path("right.png"), Path("wrong.png")});
  ASSERT_EQ(psnr.size(), 3u);
  EXPECT_GT(psnr[1] - psnr[0], 5.5);
  EXPECT_NEAR(psnr[2], psnr[0], 1e-9);
}

// `kernels`: the drawing over a photo, the report of the field `photo` restores with, and the
// timing flags it reports taking.
TEST_F(CliResults, KernelsOptions) {
  const std::string blurred = DemoBlurred();
  ASSERT_EQ(RunTool("photo " + blurred + " " + DemoMotion() + " -o " + Path("out.png") +
                    " --report " + Path("photo.json"))
                .status,
            0);
  const ToolRun r = RunTool("kernels " + DemoMotion() + " -o " + Path("k.png") + " --report " +
                            Path("k.json") + " --photo " + blurred);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(ReadImage(Path("k.png")).size(), cv::Size(600, 400));
  const nlohmann::json k = ReadJson(Path("k.json")), photo = ReadJson(Path("photo.json"));
  // The same exposure gives the same field as the photo's (demo: 22x12 tiles, 27 px at most).
  EXPECT_EQ(k["grid"], photo["kernels"]["grid"]);
  EXPECT_EQ(k["max_extent_px"], photo["kernels"]["max_extent_px"]);
  EXPECT_EQ(k["max_extent_px"].get<double>(), 27.0);
  EXPECT_EQ(k["timing"]["exposure_start_s"].get<double>(), 0.2);
  EXPECT_EQ(k["timing"]["readout_source"], "camera");

  const ToolRun t = RunTool("kernels " + DemoMotion() + " --readout 0.03 --time-offset 0.01 -o " +
                            Path("k2.png") + " --report " + Path("k2.json"));
  ASSERT_EQ(t.status, 0) << t.err;
  const nlohmann::json k2 = ReadJson(Path("k2.json"));
  EXPECT_EQ(k2["timing"]["readout_s"].get<double>(), 0.03);
  EXPECT_EQ(k2["timing"]["readout_source"], "--readout");
  EXPECT_EQ(k2["timing"]["time_offset_s"].get<double>(), 0.01);
  EXPECT_EQ(k2["timing"]["time_offset_source"], "--time-offset");
  EXPECT_NE(k2["tiles"], k["tiles"]);  // another moment and readout: other kernels
}

// `simulate`: --noise adds noise of that σ (here in linear values, --linear), --seed repeats it.
TEST_F(CliResults, SimulateNoiseSeedAndLinear) {
  const std::string sharp = (DemoDir() / "coffee.png").string();
  const std::string base = "simulate " + sharp + " " + DemoMotion() + " --linear -o ";
  ASSERT_EQ(RunTool(base + Path("clean.png")).status, 0);
  ASSERT_EQ(RunTool(base + Path("a.png") + " --noise 0.02 --seed 1").status, 0);
  ASSERT_EQ(RunTool(base + Path("b.png") + " --noise 0.02 --seed 1").status, 0);
  ASSERT_EQ(RunTool(base + Path("c.png") + " --noise 0.02 --seed 2").status, 0);
  const cv::Mat clean = ReadImage(Path("clean.png"), true), a = ReadImage(Path("a.png"), true);
  EXPECT_EQ(cv::norm(a, ReadImage(Path("b.png"), true), cv::NORM_INF), 0);     // the same seed
  EXPECT_GT(cv::norm(a, ReadImage(Path("c.png"), true), cv::NORM_INF), 0.05);  // another
  // The added noise, measured where no pixel clips at 0 or 1 (mid-grey of the clean image).
  cv::Mat diff = a - clean, grey, mid;
  cv::cvtColor(clean, grey, cv::COLOR_BGR2GRAY);
  mid = (grey > 0.1) & (grey < 0.9);
  cv::Scalar mean, sd;
  cv::meanStdDev(diff, mean, sd, mid);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(sd[c], 0.02, 0.002) << c;  // 8-bit rounding adds ≈ 0.0011 in quadrature
    EXPECT_NEAR(mean[c], 0, 0.002) << c;
  }
}
}  // namespace
}  // namespace unshake::e2e
