// Restore timings: every method at 1, 2, 8 and 12 MP (RGB, one kernel field of 4x3 tiles of
// a 31 px kernel), and the bare FFT cost of the same sizes, measured in the same process.
// Commands: docs/benchmarks.md, "## Restore".
#include <benchmark/benchmark.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "unshake/image/fft.h"
#include "unshake/restore/deconvolve.h"

namespace unshake {
namespace {

cv::Size SizeOf(int megapixels) {
  switch (megapixels) {
    case 1:
      return {1152, 864};
    case 2:
      return {1920, 1080};
    case 8:
      return {3264, 2448};
    default:
      return {4000, 3000};
  }
}

cv::Mat TestImage(cv::Size size) {
  cv::Mat image(size, CV_32FC3);
  cv::randu(image, 0.0f, 1.0f);
  cv::GaussianBlur(image, image, cv::Size(0, 0), 2.0);
  return image;
}

cv::Mat Kernel31() {
  cv::Mat k = cv::Mat::zeros(31, 31, CV_32F);
  for (int i = 0; i < 31; ++i) k.at<float>(15 + static_cast<int>(6 * std::sin(i * 0.2)), i) = 1;
  return k / cv::sum(k)[0];
}

KernelField Field(cv::Size size) {
  return KernelField(size.width, size.height, 4, 3, std::vector<cv::Mat>(12, Kernel31()));
}

void BM_Restore(benchmark::State& state) {
  const cv::Size size = SizeOf(static_cast<int>(state.range(0)));
  const cv::Mat image = TestImage(size);
  const KernelField field = Field(size);
  DeconvOptions options;
  options.method = static_cast<DeconvMethod>(state.range(1));
  options.noise_sigma = 0.005;
  for (auto _ : state) benchmark::DoNotOptimize(DeconvolveField(image, field, options));
  const double mp = size.area() / 1e6;
  state.counters["MP"] = mp;
  state.counters["s_per_MP"] = benchmark::Counter(
      mp, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.SetLabel(MethodName(options.method));
}

// One forward + inverse real FFT pair per channel of the whole (fast-sized) image: the cost
// of a single Fourier-domain pass, the unit the restore times are compared with.
void BM_BareFft(benchmark::State& state) {
  const cv::Size size = SizeOf(static_cast<int>(state.range(0)));
  const int rows = FastFftSize(size.height + 64), cols = FastFftSize(size.width + 64);
  const RealFft2d& fft = RealFft2d::Get(rows, cols);
  RealBuffer real(static_cast<std::size_t>(rows) * cols, 0.5f);
  ComplexBuffer spectrum(fft.spectrum_size());
  for (auto _ : state) {
#pragma omp parallel for num_threads(2)
    for (int c = 0; c < 3; ++c) {
      thread_local RealBuffer r;
      thread_local ComplexBuffer s;
      r.assign(real.begin(), real.end());
      s.resize(spectrum.size());
      fft.Forward(r.data(), s.data());
      fft.Inverse(s.data(), r.data());
    }
  }
  state.counters["MP"] = size.area() / 1e6;
}

// A field whose kernels turn and stretch from tile to tile (8×6 tiles of 7-31 px lines): the
// tiled model against the exact EFF refinement (docs/restore.md, "Exact forward model across
// tiles"), hl, RGB; arg 0: 0.25 MP (512×512) or 1 MP, arg 1: ForwardModel (1 tiles, 2 eff).
KernelField VaryingField(cv::Size size) {
  std::vector<cv::Mat> kernels;
  for (int ty = 0; ty < 6; ++ty) {
    for (int tx = 0; tx < 8; ++tx) {
      const int length = 7 + 8 * ((tx + 2 * ty) % 4);
      const double angle = 0.4 * tx + 0.7 * ty;
      cv::Mat k = cv::Mat::zeros(length, length, CV_32F);
      const double c = length / 2;
      for (int i = 0; i < 4 * length; ++i) {
        const double t = (i / (4.0 * length) - 0.5) * (length - 1);
        k.at<float>(static_cast<int>(std::lround(c + t * std::sin(angle))),
                    static_cast<int>(std::lround(c + t * std::cos(angle)))) += 1;
      }
      kernels.push_back(k / cv::sum(k)[0]);
    }
  }
  return KernelField(size.width, size.height, 8, 6, kernels);
}

void BM_ForwardModel(benchmark::State& state) {
  const cv::Size size = state.range(0) == 0 ? cv::Size(512, 512) : SizeOf(1);
  const cv::Mat image = TestImage(size);
  const KernelField field = VaryingField(size);
  DeconvOptions options;
  options.method = DeconvMethod::kHl;
  options.noise_sigma = 0.005;
  options.forward_model = static_cast<ForwardModel>(state.range(1));
  for (auto _ : state) benchmark::DoNotOptimize(DeconvolveField(image, field, options));
  state.counters["MP"] = size.area() / 1e6;
  state.SetLabel(ForwardModelName(options.forward_model));
}

}  // namespace

BENCHMARK(BM_ForwardModel)
    ->ArgsProduct({{0, 1},
                   {static_cast<int>(ForwardModel::kTiles), static_cast<int>(ForwardModel::kEff)}})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->Iterations(2);
BENCHMARK(BM_BareFft)->Arg(1)->Arg(2)->Arg(8)->Arg(12)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Restore)
    ->ArgsProduct({{1, 2, 8, 12},
                   {static_cast<int>(DeconvMethod::kWiener), static_cast<int>(DeconvMethod::kGauss),
                    static_cast<int>(DeconvMethod::kHl), static_cast<int>(DeconvMethod::kRl)}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

}  // namespace unshake

BENCHMARK_MAIN();
