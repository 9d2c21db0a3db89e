// The cost of camera translation (docs/translation.md): the kernel field of a 12 MP photo and
// the simulator, rotation only (arg 0) and with a wrist pivot in front of a depth grid (arg 1).
#include <benchmark/benchmark.h>

#include "unshake/kernel/kernel_field.h"
#include "unshake/sensor/imu_readers.h"
#include "unshake/sim/simulate.h"

namespace unshake {
namespace {

struct Setup {
  ImuLog log = ReadImuLog(UNSHAKE_DATA_DIR "/phone_gyro/gyro_train.txt");
  Camera camera;
  Exposure exposure;
  CameraMotion rotation, translation;

  Setup() : rotation(Make()), translation(rotation) {
    translation.SetTranslation(CameraTranslation::AboutPivot({0, 0.05, -0.25}),
                               SceneDepth::Grid(3, 2, {0.3, 0.5, 0.8, 0.4, 0.6, 1.0}));
  }
  CameraMotion Make() {
    camera.width = 4032;
    camera.height = 3024;
    camera.fx = camera.fy = 3100;
    camera.cx = 2015.5;
    camera.cy = 1511.5;
    camera.readout_ns = 20000000;
    exposure.start_ns = log.begin_ns() + SecondsToNs(20.0);
    exposure.duration_ns = SecondsToNs(0.05);
    exposure.readout_ns = camera.readout_ns;
    return CameraMotion::FromGyro(log, exposure.start_ns, exposure.end_ns(), {});
  }
  const CameraMotion& Motion(int64_t with_translation) const {
    return with_translation ? translation : rotation;
  }
};

const Setup& Get() {
  static const Setup setup;
  return setup;
}

void BM_KernelField12Mp(benchmark::State& state) {
  const Setup& s = Get();
  int radius = 0;
  for (auto _ : state) {
    const KernelField field = BuildKernelField(s.Motion(state.range(0)), s.camera, s.exposure);
    radius = field.MaxRadiusX();
  }
  state.counters["max_radius_px"] = radius;
}
BENCHMARK(BM_KernelField12Mp)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_Simulate1008x756(benchmark::State& state) {
  const Setup& s = Get();
  const Camera small = s.camera.Scaled(0.25);
  cv::Mat latent(small.height, small.width, CV_32FC1);
  cv::randu(latent, 0, 1);
  for (auto _ : state) {
    benchmark::DoNotOptimize(SimulateBlur(latent, s.Motion(state.range(0)), small, s.exposure));
  }
  state.counters["subsamples"] =
      SimulationSubsamples(s.Motion(state.range(0)), small, s.exposure, 0.25);
}
BENCHMARK(BM_Simulate1008x756)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace unshake

BENCHMARK_MAIN();
