// Online calibration time against the photo pipeline's own time on a 12 MP RGB photo (issue 5:
// calibration may add at most twice the pipeline's time). The photo is a real one (kodak24
// kodim05, or a synthetic texture without ../shared/data) upscaled to 4000x3000 and blurred by
// the kernel of a real phone gyro window (phone_gyro) at the frame centre; the log given to the
// calibration is 50 ms off. Commands: docs/benchmarks.md, "## Calibration".
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "unshake/calib/online_calibration.h"
#include "unshake/calib/reblur_fit.h"
#include "unshake/image/convolve.h"
#include "unshake/image/image_io.h"
#include "unshake/kernel/psf.h"
#include "unshake/motion/camera_motion.h"
#include "unshake/pipeline/photo_pipeline.h"
#include "unshake/sensor/imu_readers.h"

namespace unshake {
namespace {

struct Photo {
  cv::Mat blurred;
  ImuLog log;
  Camera camera;  // with the wrong offset
  Exposure exposure;
};

ImuLog GyroLog() {
  const std::filesystem::path path =
      std::filesystem::path(UNSHAKE_DATA_DIR) / "phone_gyro/gyro_train.txt";
  if (std::filesystem::exists(path)) return ReadImuLog(path);
  SensorSeries g;  // a synthetic tremor when the shared data is absent
  for (int i = 0; i < 4000; ++i) {
    g.t_ns.push_back(i * 5'000'000LL);
    const double t = i * 0.005;
    g.values.emplace_back(0.3 * std::sin(2 * M_PI * 7 * t), 0.25 * std::cos(2 * M_PI * 5 * t),
                          0.05);
  }
  return ImuLog(std::move(g));
}

const Photo& TwelveMegapixels() {
  static const Photo photo = [] {
    const std::filesystem::path path =
        std::filesystem::path(UNSHAKE_DATA_DIR) / "kodak24/kodim05.png";
    cv::Mat sharp;
    if (std::filesystem::exists(path)) {
      sharp = ReadImage(path);
    } else {
      sharp = cv::Mat(500, 500, CV_32FC3);
      cv::randu(sharp, 0.0f, 1.0f);
      cv::GaussianBlur(sharp, sharp, cv::Size(0, 0), 2.0);
    }
    cv::resize(sharp, sharp, cv::Size(4000, 3000), 0, 0, cv::INTER_CUBIC);
    Photo p{cv::Mat(), GyroLog(), Camera{}, Exposure{}};
    p.camera.width = 4000;
    p.camera.height = 3000;
    p.camera.fx = p.camera.fy = 3200;
    p.camera.cx = 1999.5;
    p.camera.cy = 1499.5;
    p.exposure.start_ns = p.log.begin_ns() + 83'000'000'000LL;
    p.exposure.duration_ns = 40'000'000;
    const CameraMotion motion =
        CameraMotion::FromGyro(p.log, p.exposure.start_ns, p.exposure.end_ns(), {});
    const cv::Mat kernel =
        RasterizePsf(DenseTrajectory(motion, p.camera, p.exposure, {1999.5, 1499.5}));
    p.blurred = QuantizeLikeFile(ConvolveFft(sharp, kernel));
    p.camera.time_offset_ns = 50'000'000;  // the log is 50 ms off
    return p;
  }();
  return photo;
}

void BM_PhotoPipeline12MP(benchmark::State& state) {
  const Photo& p = TwelveMegapixels();
  PhotoOptions o;
  o.camera = p.camera;
  o.camera.time_offset_ns = 0;
  o.exposure = p.exposure;
  for (auto _ : state) benchmark::DoNotOptimize(DeblurPhoto(p.blurred, p.log, o));
}

void BM_Calibration12MP(benchmark::State& state) {
  const Photo& p = TwelveMegapixels();
  OnlineCalibrationResult r;
  for (auto _ : state) {
    r = CalibrateOnline(p.blurred, p.log, p.camera, p.exposure, Eigen::Vector3d::Zero());
  }
  state.counters["offset_ms"] = r.estimated_time_offset_ns * 1e-6;  // truth: 0
  state.counters["evaluations"] = r.summary.evaluations;
  state.counters["confidence"] = r.confidence;
  state.counters["applied"] = r.applied;
  if (std::getenv("UNSHAKE_CALIB_VERBOSE")) {  // the basins and how each measure saw them
    for (const auto& c : r.summary.candidates) {
      std::fprintf(stderr, "candidate %.2f ms: spectral %.5f sparsity %.5f autocorrelation %.6f\n",
                   c.offset_s * 1e3, c.fine_cost, c.checks[0], c.checks[1]);
    }
    const auto& s = r.summary;
    if (!s.patch_agreement.empty()) {
      std::fprintf(
          stderr,
          "detail %.4f, patch agreement %.2f %.2f %.2f, beats given %.2f %.2f %.2f; texture %.3g\n",
          s.detail, s.patch_agreement[0], s.patch_agreement[1], s.patch_agreement[2],
          s.patch_beats_given[0], s.patch_beats_given[1], s.patch_beats_given[2], s.texture);
    }
  }
}

// The reblur fit alone (calib/reblur_fit.h), from the true parameters: CalibrateOnline runs it
// only for an estimate it applies, which this photo's is not (too little detail), so the
// calibration's time with it is BM_Calibration12MP + this.
void BM_ReblurFit12MP(benchmark::State& state) {
  const Photo& p = TwelveMegapixels();
  Camera truth = p.camera;
  truth.time_offset_ns = 0;
  const MotionParameters start{0, Eigen::Vector3d::Zero(), p.exposure.readout_ns,
                               truth.cam_from_imu};
  ReblurFitResult r;
  for (auto _ : state) r = FitByReblur(p.blurred, p.log, truth, p.exposure, start);
  state.counters["offset_ms"] = r.parameters.time_offset_ns * 1e-6;  // truth: 0
  state.counters["evaluations"] = r.evaluations;
  state.counters["scale"] = r.scale;
}

BENCHMARK(BM_PhotoPipeline12MP)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK(BM_Calibration12MP)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK(BM_ReblurFit12MP)->Unit(benchmark::kMillisecond)->Iterations(2);

}  // namespace
}  // namespace unshake

BENCHMARK_MAIN();
