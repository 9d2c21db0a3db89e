// The re-blur residual per block (guard/reblur_residual.h) against what restoring gained
// there: real kodak photos blurred by real phone-gyro windows, restored by the photo pipeline
// with the log check off, with the right log, another moment's log, and the right log's kernels
// shortened (--short-scale: kernels too short, as where a near object's parallax is missed).
// Prints, per case, the residual's quantiles and the PSNR gain, and per residual bin the blocks'
// mean gain over the input.
//
//   build/bench/reblur_guard_bench [--photos 01,05,...] [--wrong-shift S] [--short-scale K]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "unshake/guard/reblur_residual.h"
#include "unshake/image/image_io.h"
#include "unshake/image/metrics.h"
#include "unshake/pipeline/photo_pipeline.h"
#include "unshake/sensor/imu_readers.h"
#include "unshake/sim/simulate.h"

namespace unshake {
namespace {

struct Flags {
  std::vector<std::string> photos = {"01", "03", "05", "08", "11", "12"};
  double wrong_shift_s = 7.3, short_scale = 0.7;
};

Flags Parse(int argc, char** argv) {
  Flags f;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--photos") {
      f.photos.clear();
      std::stringstream s(v);
      for (std::string p; std::getline(s, p, ',');) f.photos.push_back(p);
    } else if (a == "--wrong-shift") {
      f.wrong_shift_s = std::stod(v);
    } else if (a == "--short-scale") {
      f.short_scale = std::stod(v);
    } else {
      std::fprintf(stderr, "unknown flag %s\n", a.c_str());
      std::exit(2);
    }
  }
  return f;
}

ImuLog Scaled(const ImuLog& log, double scale) {
  SensorSeries g = log.gyro_rad_s();
  for (auto& w : g.values) w *= scale;
  return ImuLog(g, {}, {}, "scaled");
}

double BlockPsnr(const cv::Mat& a, const cv::Mat& b, const cv::Rect& r) {
  return Psnr(a(r).clone(), b(r).clone());
}

constexpr double kBins[] = {0, 1, 1.5, 2, 3, 4, 6, 1e9};
constexpr int kBinCount = 7;

int Main(int argc, char** argv) {
  const Flags f = Parse(argc, argv);
  const std::string data =
      std::getenv("UNSHAKE_DATA") ? std::getenv("UNSHAKE_DATA") : UNSHAKE_DATA_DIR;
  const ImuLog log = ReadImuLog(data + "/phone_gyro/gyro_train.txt");
  const double t0 = log.gyro_rad_s().t_ns.front() * 1e-9;
  std::printf("%-8s %-6s %7s %6s %6s %6s %6s\n", "photo", "case", "gain", "p50", "p90", "p99",
              "max");
  for (const std::string& kind : {std::string("right"), std::string("wrong"), std::string("short")}) {
    std::vector<double> bin_gain(kBinCount, 0);
    std::vector<int> bin_count(kBinCount, 0);
    for (std::size_t k = 0; k < f.photos.size(); ++k) {
      const cv::Mat sharp = ReadImage(data + "/kodak24/kodim" + f.photos[k] + ".png");
      const double at = 20 + std::fmod(23.7 * k, 150.0);
      Camera camera;
      camera.width = sharp.cols, camera.height = sharp.rows, camera.fx = camera.fy = 600;
      camera.cx = (sharp.cols - 1) / 2.0, camera.cy = (sharp.rows - 1) / 2.0;
      camera.readout_ns = SecondsToNs(0.02);
      const Exposure e{SecondsToNs(t0 + at), SecondsToNs(0.06), camera.readout_ns};
      const CameraMotion motion = CameraMotion::FromGyro(log, e.start_ns, e.end_ns(), {});
      SimulateOptions so;
      so.noise_sigma = 0.003;
      so.seed = k;
      const cv::Mat blurred = QuantizeLikeFile(SimulateBlur(sharp, motion, camera, e, so));
      PhotoOptions o;
      o.camera = camera;
      o.exposure = e;
      o.guard.check_log = false;
      if (kind == "wrong") o.exposure.start_ns += SecondsToNs(f.wrong_shift_s);
      const ImuLog given = kind == "short" ? Scaled(log, f.short_scale) : log;
      const PhotoResult r = DeblurPhoto(blurred, given, o);
      const cv::Mat latent = QuantizeLikeFile(r.latent);
      const ReblurResidual res =
          MeasureReblurResidual(blurred, r.latent, r.field, r.deconv.noise_sigma);
      std::vector<float> values;
      for (int y = 0; y < res.ratio.rows; ++y) {
        for (int x = 0; x < res.ratio.cols; ++x) {
          if (!res.valid.at<uchar>(y, x)) continue;
          const float v = res.ratio.at<float>(y, x);
          values.push_back(v);
          const cv::Rect block = cv::Rect(x * res.block_px, y * res.block_px, res.block_px,
                                          res.block_px) &
                                 cv::Rect(0, 0, sharp.cols, sharp.rows);
          const double gain = BlockPsnr(sharp, latent, block) - BlockPsnr(sharp, blurred, block);
          for (int b = 0; b < kBinCount; ++b)
            if (v >= kBins[b] && v < kBins[b + 1]) bin_gain[b] += gain, ++bin_count[b];
        }
      }
      std::sort(values.begin(), values.end());
      auto q = [&](double p) {
        return values.empty() ? 0.0 : values[std::min(values.size() - 1, std::size_t(p * values.size()))];
      };
      std::printf("kodim%-3s %-6s %+7.2f %6.2f %6.2f %6.2f %6.2f  sigma %.4f\n", f.photos[k].c_str(),
                  kind.c_str(), Psnr(sharp, latent) - Psnr(sharp, blurred), q(0.5), q(0.9), q(0.99),
                  values.empty() ? 0.0 : values.back(), r.deconv.noise_sigma);
      std::fflush(stdout);
    }
    for (int b = 0; b < kBinCount; ++b)
      std::printf("  %s residual [%.1f, %.1f): %4d blocks, mean gain %+.2f dB\n", kind.c_str(),
                  kBins[b], std::min(kBins[b + 1], 99.0), bin_count[b],
                  bin_count[b] ? bin_gain[b] / bin_count[b] : 0.0);
  }
  return 0;
}

}  // namespace
}  // namespace unshake

int main(int argc, char** argv) { return unshake::Main(argc, argv); }
