// Low light (docs/photo.md, "Low light"): kodak photos blurred by real phone-gyro windows with
// heavy noise, restored by the photo pipeline, then denoised by non-local means matched to the
// noise left in the result (h = --h-scale × the result's estimated noise, in sRGB code values),
// against the plain result, in the same run. sRGB PSNR over the input.
//
//   build/bench/low_light_bench [--photos 01,05,...] [--noises 0.01,0.03] [--h-scales 0.5,1,2]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <opencv2/photo.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "unshake/image/color.h"
#include "unshake/image/image_io.h"
#include "unshake/image/metrics.h"
#include "unshake/pipeline/photo_pipeline.h"
#include "unshake/restore/noise.h"
#include "unshake/sensor/imu_readers.h"
#include "unshake/sim/simulate.h"

namespace unshake {
namespace {

std::vector<std::string> SplitList(const std::string& v) {
  std::vector<std::string> out;
  std::stringstream s(v);
  for (std::string p; std::getline(s, p, ',');) out.push_back(p);
  return out;
}

struct Flags {
  std::vector<std::string> photos = {"01", "04", "08", "12"};
  std::vector<double> noises = {0.01, 0.03, 0.05}, h_scales = {0.5, 1, 2};
};

Flags Parse(int argc, char** argv) {
  Flags f;
  auto numbers = [](const std::string& v) {
    std::vector<double> out;
    for (const std::string& p : SplitList(v)) out.push_back(std::stod(p));
    return out;
  };
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--photos") {
      f.photos = SplitList(v);
    } else if (a == "--noises") {
      f.noises = numbers(v);
    } else if (a == "--h-scales") {
      f.h_scales = numbers(v);
    } else {
      std::fprintf(stderr, "unknown flag %s\n", a.c_str());
      std::exit(2);
    }
  }
  return f;
}

int Main(int argc, char** argv) {
  const Flags f = Parse(argc, argv);
  const std::string data =
      std::getenv("UNSHAKE_DATA") ? std::getenv("UNSHAKE_DATA") : UNSHAKE_DATA_DIR;
  const ImuLog log = ReadImuLog(data + "/phone_gyro/gyro_train.txt");
  const double t0 = log.gyro_rad_s().t_ns.front() * 1e-9;
  std::printf("%-8s %6s %7s %7s %7s", "photo", "noise", "input", "plain", "σ_out");
  for (double h : f.h_scales) std::printf("  nlm×%-4.2g", h);
  std::printf("\n");
  std::vector<double> plain_sum(f.noises.size()), nlm_sum(f.noises.size() * f.h_scales.size());
  for (std::size_t k = 0; k < f.photos.size(); ++k) {
    const cv::Mat sharp = ReadImage(data + "/kodak24/kodim" + f.photos[k] + ".png");
    const cv::Mat sharp_srgb = LinearToSrgb(sharp);
    for (std::size_t n = 0; n < f.noises.size(); ++n) {
      Camera camera;
      camera.width = sharp.cols, camera.height = sharp.rows, camera.fx = camera.fy = 600;
      camera.cx = (sharp.cols - 1) / 2.0, camera.cy = (sharp.rows - 1) / 2.0;
      camera.readout_ns = SecondsToNs(0.02);
      Exposure e{SecondsToNs(t0 + 20 + 23.7 * k), SecondsToNs(0.06), camera.readout_ns};
      const CameraMotion motion = CameraMotion::FromGyro(log, e.start_ns, e.end_ns(), {});
      SimulateOptions so;
      so.noise_sigma = f.noises[n];
      so.seed = static_cast<int>(k);
      const cv::Mat blurred = QuantizeLikeFile(SimulateBlur(sharp, motion, camera, e, so));
      PhotoOptions o;
      o.camera = camera;
      o.exposure = e;

      const PhotoResult r = DeblurPhoto(blurred, log, o);
      const cv::Mat out8 = EncodeForWriting(r.latent, {});
      const double input = Psnr(sharp_srgb, LinearToSrgb(blurred));
      cv::Mat outf;
      out8.convertTo(outf, CV_32F, 1.0 / 255);
      const double plain = Psnr(sharp_srgb, outf) - input;
      const double sigma_out = EstimateNoiseSigma(outf) * 255;
      plain_sum[n] += plain;
      std::printf("kodim%-3s %6.3f %7.2f %+7.2f %7.2f", f.photos[k].c_str(), f.noises[n], input,
                  plain, sigma_out);
      for (std::size_t h = 0; h < f.h_scales.size(); ++h) {
        cv::Mat denoised8, denoised;
        const float strength = static_cast<float>(f.h_scales[h] * sigma_out);
        cv::fastNlMeansDenoisingColored(out8, denoised8, strength, strength);
        denoised8.convertTo(denoised, CV_32F, 1.0 / 255);
        const double g = Psnr(sharp_srgb, denoised) - input;
        nlm_sum[n * f.h_scales.size() + h] += g;
        std::printf("  %+8.2f", g);
      }
      std::printf("\n");
    }
  }
  for (std::size_t n = 0; n < f.noises.size(); ++n) {
    std::printf("mean σ %.3f: plain %+.2f", f.noises[n], plain_sum[n] / f.photos.size());
    for (std::size_t h = 0; h < f.h_scales.size(); ++h) {
      std::printf("  nlm×%g %+.2f", f.h_scales[h],
                  nlm_sum[n * f.h_scales.size() + h] / f.photos.size());
    }
    std::printf("\n");
  }
  return 0;
}

}  // namespace
}  // namespace unshake

int main(int argc, char** argv) { return unshake::Main(argc, argv); }
