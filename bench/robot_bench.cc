// Robot side camera: inter-frame velocity and deconvolution of one 640x480 frame (target:
// <= 10 ms on one core for velocity + deconvolution), plus the evaluation helpers that
// bench/robot_eval.sh uses:
//   robot_bench --write-sequences=DIR [--walls=PATH:SCALE,...]
//                                       simulated wall sequences (sharp, plain, coded) as PNGs
//   robot_bench --sift A.png B.png      SIFT matches and RANSAC inliers between two frames
// Without those flags it runs the benchmarks (OMP_NUM_THREADS=1 for one core).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "unshake/image/image_io.h"
#include "unshake/kernel/linear_kernel.h"
#include "unshake/motion/template_matching.h"
#include "unshake/restore/linear_blur.h"
#include "unshake/sim/wall_sequence.h"

namespace {

using namespace unshake;

WallSequenceOptions JudgedLike(bool coded, int frames) {
  WallSequenceOptions o;  // 640x480, 900 px/s, 30 fps
  o.frames = frames;
  o.wall_scale = 2.0;
  o.shutter =
      coded ? ShutterTimeline::Coded(RaskarCode(), 1'000'000) : ShutterTimeline::Plain(26'000'000);
  return o;
}

struct Fixture {
  std::vector<cv::Mat> gray, colour;
  cv::Mat kernel;
  Fixture() {
    const cv::Mat wall =
        ReadImage(std::string(UNSHAKE_DATA_DIR) + "/lai2016/sharp_text/text_01.png");
    const WallSequence s = SimulateWallSequence(wall, JudgedLike(true, 2));
    colour = s.blurred;
    for (const cv::Mat& f : s.blurred) {
      cv::Mat g;
      cv::cvtColor(f, g, cv::COLOR_BGR2GRAY);
      gray.push_back(g);
    }
    kernel = s.kernel;
  }
};

const Fixture& Data() {
  static const Fixture f;
  return f;
}

void BM_RobotVelocityPair(benchmark::State& state) {
  const Fixture& d = Data();
  TemplateMatchOptions o;
  for (auto _ : state) benchmark::DoNotOptimize(MatchFramePair(d.gray[0], d.gray[1], o));
}
BENCHMARK(BM_RobotVelocityPair)->Unit(benchmark::kMillisecond);

void BM_RobotDeblurDirectGray(benchmark::State& state) {
  const Fixture& d = Data();
  LinearDeblurOptions o;
  o.noise_sigma = 0.002;
  const LinearDeblurrer deblurrer(d.gray[0].size(), d.kernel, o);  // plans and spectra cached
  for (auto _ : state) benchmark::DoNotOptimize(deblurrer.Deblur(d.gray[0]));
}
BENCHMARK(BM_RobotDeblurDirectGray)->Unit(benchmark::kMillisecond);

// The target: velocity from the previous frame + deconvolution, one gray 640x480 frame.
void BM_RobotFrameGray(benchmark::State& state) {
  const Fixture& d = Data();
  LinearDeblurOptions o;
  o.noise_sigma = 0.002;
  const LinearDeblurrer deblurrer(d.gray[0].size(), d.kernel, o);
  TemplateMatchOptions m;  // the real-time setting: two patches per pair
  m.patches = 2;
  m.candidates = 48;
  m.refine_iterations = 20;
  for (auto _ : state) {
    const PairDisplacement p = MatchFramePair(d.gray[0], d.gray[1], m);
    benchmark::DoNotOptimize(p);
    benchmark::DoNotOptimize(deblurrer.Deblur(d.gray[1]));
  }
}
BENCHMARK(BM_RobotFrameGray)->Unit(benchmark::kMillisecond);

void BM_RobotFrameColour(benchmark::State& state) {
  const Fixture& d = Data();
  LinearDeblurOptions o;
  o.noise_sigma = 0.002;
  const LinearDeblurrer deblurrer(d.colour[0].size(), d.kernel, o);
  for (auto _ : state) {
    benchmark::DoNotOptimize(MatchFramePair(d.colour[0], d.colour[1]));
    benchmark::DoNotOptimize(deblurrer.Deblur(d.colour[1]));
  }
}
BENCHMARK(BM_RobotFrameColour)->Unit(benchmark::kMillisecond);

// The border-aware solve the command runs by default (80 conjugate-gradient iterations).
void BM_RobotDeblurBorderAwareGray(benchmark::State& state) {
  const Fixture& d = Data();
  LinearDeblurOptions o;
  o.noise_sigma = 0.002;
  o.iterations = static_cast<int>(state.range(0));
  const LinearDeblurrer deblurrer(d.gray[0].size(), d.kernel, o);
  for (auto _ : state) benchmark::DoNotOptimize(deblurrer.Deblur(d.gray[0]));
}
BENCHMARK(BM_RobotDeblurBorderAwareGray)->Arg(20)->Arg(80)->Unit(benchmark::kMillisecond);

// `walls`: "PATH:SCALE" items, comma-separated (empty: the three lai2016 text walls); each
// wall's sequences go to DIR/<file stem>/{sharp,plain,coded}.
int WriteSequences(const std::filesystem::path& dir, const std::string& walls) {
  std::vector<std::pair<std::string, double>> list;
  const std::string lai = std::string(UNSHAKE_DATA_DIR) + "/lai2016/sharp_text/";
  // text_02 and text_03 are smaller photos: scaled to give a 640x480 sequence too.
  if (walls.empty())
    list = {{lai + "text_01.png", 2.0}, {lai + "text_02.png", 2.4}, {lai + "text_03.png", 2.4}};
  for (std::size_t at = 0; at < walls.size();) {
    const std::size_t end = std::min(walls.find(',', at), walls.size());
    const std::string item = walls.substr(at, end - at);
    const std::size_t colon = item.rfind(':');
    if (colon == std::string::npos) {
      std::fprintf(stderr, "--walls: expected PATH:SCALE, got %s\n", item.c_str());
      return 2;
    }
    list.emplace_back(item.substr(0, colon), std::stod(item.substr(colon + 1)));
    at = end + 1;
  }
  for (const auto& [path, scale] : list) {
    const cv::Mat wall = ReadImage(path);
    const std::string name = std::filesystem::path(path).stem().string();
    for (const bool coded : {false, true}) {
      WallSequenceOptions o = JudgedLike(coded, 6);
      o.seed = coded ? 2 : 1;
      o.wall_scale = scale;
      const WallSequence s = SimulateWallSequence(wall, o);
      const std::filesystem::path sub = dir / name / (coded ? "coded" : "plain");
      std::filesystem::create_directories(sub);
      std::filesystem::create_directories(dir / name / "sharp");
      for (std::size_t k = 0; k < s.blurred.size(); ++k) {
        char file[32];
        std::snprintf(file, sizeof file, "frame_%02zu.png", k);
        WriteImage(sub / file, s.blurred[k]);
        if (coded) WriteImage(dir / name / "sharp" / file, s.sharp[k]);
      }
    }
  }
  return 0;
}

int Sift(const char* a_path, const char* b_path) {
  const cv::Mat a = cv::imread(a_path, cv::IMREAD_GRAYSCALE),
                b = cv::imread(b_path, cv::IMREAD_GRAYSCALE);
  if (a.empty() || b.empty()) {
    std::fprintf(stderr, "cannot read %s or %s\n", a_path, b_path);
    return 2;
  }
  auto sift = cv::SIFT::create();
  std::vector<cv::KeyPoint> ka, kb;
  cv::Mat da, db;
  sift->detectAndCompute(a, cv::noArray(), ka, da);
  sift->detectAndCompute(b, cv::noArray(), kb, db);
  int good = 0, inliers = 0;
  if (!da.empty() && !db.empty()) {
    cv::BFMatcher matcher(cv::NORM_L2);
    std::vector<std::vector<cv::DMatch>> knn;
    matcher.knnMatch(da, db, knn, 2);
    std::vector<cv::Point2f> pa, pb;
    for (const auto& m : knn) {
      if (m.size() == 2 && m[0].distance < 0.75f * m[1].distance) {  // Lowe's ratio test
        pa.push_back(ka[m[0].queryIdx].pt);
        pb.push_back(kb[m[0].trainIdx].pt);
      }
    }
    good = static_cast<int>(pa.size());
    if (good >= 8) {
      std::vector<uchar> mask;
      cv::findFundamentalMat(pa, pb, cv::FM_RANSAC, 1.0, 0.999, mask);
      for (uchar m : mask) inliers += m ? 1 : 0;
    }
  }
  std::printf(
      "{\"keypoints_a\": %zu, \"keypoints_b\": %zu, \"ratio_matches\": %d, \"inliers\": %d}\n",
      ka.size(), kb.size(), good, inliers);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && std::strncmp(argv[1], "--write-sequences=", 18) == 0) {
    const bool walls = argc == 3 && std::strncmp(argv[2], "--walls=", 8) == 0;
    if (argc > 2 && !walls) {
      std::fprintf(stderr, "usage: robot_bench --write-sequences=DIR [--walls=PATH:SCALE,...]\n");
      return 2;
    }
    return WriteSequences(argv[1] + 18, walls ? argv[2] + 8 : "");
  }
  if (argc == 4 && std::strcmp(argv[1], "--sift") == 0) return Sift(argv[2], argv[3]);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
