// The photo pipeline's stages at 640x480, 1920x1080 and 4000x3000, and a 12 MP RGB photo end
// to end (JPEG in, JPEG out). Each size also times a bare FFT pass (forward + inverse of every
// channel of the frame) in the same process: ratios to it survive a noisy machine.
#include <benchmark/benchmark.h>
#include <malloc.h>

#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "unshake/image/fft.h"
#include "unshake/image/image_io.h"
#include "unshake/image/mat_allocator.h"
#include "unshake/motion/camera_motion.h"
#include "unshake/pipeline/photo_pipeline.h"
#include "unshake/sensor/imu_readers.h"
#include "unshake/sim/simulate.h"

namespace unshake {
namespace {

// A real gyro recording that ships with the project (GoPro HERO6, demo/).
const ImuLog& DemoLog() {
  static const ImuLog log = ReadImuLog(std::string(UNSHAKE_SOURCE_DIR) + "/demo/hero6.raw");
  return log;
}

// The demo's camera widened to the size, with the same field of view.
PhotoOptions Options(int width, int height) {
  PhotoOptions o;
  o.camera.width = width;
  o.camera.height = height;
  o.camera.fx = o.camera.fy = 500.0 * width / 600.0;
  o.camera.cx = (width - 1) / 2.0;
  o.camera.cy = (height - 1) / 2.0;
  o.camera.readout_ns = 20000000;
  o.exposure.start_ns = 200000000;
  o.exposure.duration_ns = int64_t{100000000} * 640 / width;  // keep blur ~25-40 px at every size
  o.exposure.readout_ns = o.camera.readout_ns;
  // The photo is not blurred by this log, so the guard's log check would keep the input and
  // the benchmarks would time no restoration.
  o.guard.check_log = false;
  return o;
}

cv::Mat Photo(int width, int height) {
  static const cv::Mat coffee = ReadImage(std::string(UNSHAKE_SOURCE_DIR) + "/demo/coffee.png");
  cv::Mat out;
  cv::resize(coffee, out, cv::Size(width, height), 0, 0, cv::INTER_CUBIC);
  return out;
}

const std::pair<int, int> kSizes[] = {{640, 480}, {1920, 1080}, {4000, 3000}};

void SizeArgs(benchmark::internal::Benchmark* b) {
  for (auto [w, h] : kSizes) b->Args({w, h});
  b->Unit(benchmark::kMillisecond)->UseRealTime();
}

void BM_BareFft(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const int rows = FastFftSize(h), cols = FastFftSize(w);
  const RealFft2d& fft = RealFft2d::Get(rows, cols, 2);
  RealBuffer real(static_cast<std::size_t>(rows) * cols, 0.5f);
  ComplexBuffer spectrum(fft.spectrum_size());
  for (auto _ : state) {
    for (int c = 0; c < 3; ++c) {
      fft.Forward(real.data(), spectrum.data());
      fft.Inverse(spectrum.data(), real.data());
    }
    benchmark::DoNotOptimize(real.data());
  }
}
BENCHMARK(BM_BareFft)->Apply(SizeArgs);

void BM_GyroIntegration(benchmark::State& state) {
  const PhotoOptions o = Options(640, 480);
  for (auto _ : state) {
    benchmark::DoNotOptimize(CameraMotion::FromGyro(DemoLog(), 0, 900000000, {}));
  }
  state.SetItemsProcessed(state.iterations() * 180);  // samples in 0.9 s at ~200 Hz
  (void)o;
}
BENCHMARK(BM_GyroIntegration)->Unit(benchmark::kMicrosecond);

void BM_KernelField(benchmark::State& state) {
  const PhotoOptions o =
      Options(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  int tiles = 0;
  for (auto _ : state) {
    const KernelField field = PhotoKernelField(DemoLog(), o);
    tiles = field.size();
  }
  state.counters["tiles"] = tiles;
}
BENCHMARK(BM_KernelField)->Apply(SizeArgs);

void BM_PhotoPipeline(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const PhotoOptions o = Options(w, h);
  const cv::Mat blurred = Photo(w, h);  // content does not change the cost
  DeconvSummary summary;
  for (auto _ : state) summary = DeblurPhoto(blurred, DemoLog(), o).deconv;
  state.counters["MP"] = w * h / 1e6;
  state.counters["windows"] = summary.windows;
  state.counters["masked"] = summary.masked_windows;
}
BENCHMARK(BM_PhotoPipeline)->Apply(SizeArgs);

// 12 MP RGB, JPEG in and out: what a user waits for.
void BM_Photo12MpJpegEndToEnd(benchmark::State& state) {
  const int w = 4000, h = 3000;
  const auto dir = std::filesystem::temp_directory_path();
  const auto in = dir / "unshake_bench_in.jpg", out = dir / "unshake_bench_out.jpg";
  WriteImage(in, Photo(w, h));
  const PhotoOptions o = Options(w, h);
  for (auto _ : state) {
    const cv::Mat blurred = ReadImage(in);
    const PhotoResult r = DeblurPhoto(blurred, DemoLog(), o);
    WriteImage(out, r.latent);
  }
  std::filesystem::remove(in);
  std::filesystem::remove(out);
}
BENCHMARK(BM_Photo12MpJpegEndToEnd)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

}  // namespace
}  // namespace unshake

// As the CLI's main does (src/unshake/exe/main.cc): keep freed FFT windows for reuse.
int main(int argc, char** argv) {
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  unshake::UseHugePageMatAllocator();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
