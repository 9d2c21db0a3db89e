// The guard on photos (docs/guard.md): real kodak photos blurred by real phone-gyro windows
// (sim/simulate.h), restored by the photo pipeline with the guard's log and ghost checks off
// (plain; the skip rule on) and with the guard on, in the
// same run, against the input. Cases: the right log; another moment's log (the window moved by
// --wrong-shift seconds); a still camera; a huge blur; a very noisy photo.
//
//   build/bench/guard_bench [--photos 01,05,...] [--only 05] [--wrong-shift S] [--tolerance T]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "unshake/image/image_io.h"
#include "unshake/image/metrics.h"
#include "unshake/pipeline/photo_pipeline.h"
#include "unshake/sensor/imu_readers.h"
#include "unshake/sim/simulate.h"

namespace unshake {
namespace {

struct Flags {
  std::vector<std::string> photos = {"01", "03", "05", "08", "11", "14"};
  double wrong_shift_s = 7.3, tolerance = -1;
  std::string only;  // run this photo of --photos alone, with its window in the list
};

Flags Parse(int argc, char** argv) {
  Flags f;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const std::string v = i + 1 < argc ? argv[i + 1] : "";
    if (a == "--photos") {
      f.photos.clear();
      std::stringstream s(v);
      for (std::string p; std::getline(s, p, ',');) f.photos.push_back(p);
    } else if (a == "--wrong-shift") {
      f.wrong_shift_s = std::stod(v);
    } else if (a == "--tolerance") {
      f.tolerance = std::stod(v);
    } else if (a == "--only") {
      f.only = v;
    } else {
      std::fprintf(stderr, "unknown flag %s\n", a.c_str());
      std::exit(2);
    }
    ++i;
  }
  return f;
}

// The rate of a gyro log scaled by `scale` (a stiller hand).
ImuLog Scaled(const ImuLog& log, double scale) {
  SensorSeries g = log.gyro_rad_s();
  for (auto& w : g.values) w *= scale;
  return ImuLog(g, {}, {}, "scaled");
}

struct Case {
  std::string name;
  double start_s, exposure_s, noise, gyro_scale = 1,
                                     shift_s = 0;  // shift: the log given is another moment's
};

int Main(int argc, char** argv) {
  const Flags f = Parse(argc, argv);
  const std::string data =
      std::getenv("UNSHAKE_DATA") ? std::getenv("UNSHAKE_DATA") : UNSHAKE_DATA_DIR;
  const ImuLog log = ReadImuLog(data + "/phone_gyro/gyro_train.txt");
  const double t0 = log.gyro_rad_s().t_ns.front() * 1e-9;
  std::printf("%-8s %-10s %7s %8s %8s %8s  %s\n", "photo", "case", "blur", "input", "plain",
              "guarded", "decision");
  double worst_guarded = 1e9, right_plain = 0, right_guarded = 0;
  int rights = 0;
  for (std::size_t k = 0; k < f.photos.size(); ++k) {
    if (!f.only.empty() && f.photos[k] != f.only) continue;
    const cv::Mat sharp = ReadImage(data + "/kodak24/kodim" + f.photos[k] + ".png");
    const double at = 20 + std::fmod(23.7 * k, 150.0);
    const std::vector<Case> cases = {{"right", at, 0.06, 0.003},
                                     {"wrong-log", at, 0.06, 0.003, 1, f.wrong_shift_s},
                                     {"still", at, 0.03, 0.003, 0.02},
                                     {"huge", at, 0.3, 0.003, 2.0},
                                     {"noisy", at, 0.06, 0.03}};
    for (const Case& c : cases) {
      const ImuLog motion_log = Scaled(log, c.gyro_scale);
      Camera camera;
      camera.width = sharp.cols, camera.height = sharp.rows, camera.fx = camera.fy = 600;
      camera.cx = (sharp.cols - 1) / 2.0, camera.cy = (sharp.rows - 1) / 2.0;
      camera.readout_ns = SecondsToNs(0.02);
      Exposure e{SecondsToNs(t0 + c.start_s), SecondsToNs(c.exposure_s), camera.readout_ns};
      const CameraMotion motion = CameraMotion::FromGyro(motion_log, e.start_ns, e.end_ns(), {});
      SimulateOptions so;
      so.noise_sigma = c.noise;
      so.seed = k;
      const cv::Mat blurred = QuantizeLikeFile(SimulateBlur(sharp, motion, camera, e, so));
      PhotoOptions o;
      o.camera = camera;
      o.exposure = e;
      o.exposure.start_ns += SecondsToNs(c.shift_s);
      if (f.tolerance >= 0) o.guard.log.tolerance = f.tolerance;
      PhotoOptions plain = o;
      plain.guard.check_log = false;
      plain.guard.ghosts.enabled = false;
      const PhotoResult guarded = DeblurPhoto(blurred, motion_log, o);
      const PhotoResult unguarded = DeblurPhoto(blurred, motion_log, plain);
      const double input = Psnr(sharp, blurred);
      const double p = Psnr(sharp, QuantizeLikeFile(unguarded.latent)) - input;
      const double g = Psnr(sharp, QuantizeLikeFile(guarded.latent)) - input;
      std::printf("kodim%-3s %-10s %5.1fpx %8.2f %+8.2f %+8.2f  %s\n", f.photos[k].c_str(),
                  c.name.c_str(), guarded.report["guard"]["predicted_blur_px"].get<double>(), input,
                  p, g, guarded.report["guard"]["decision"].get<std::string>().c_str());
      const auto& ghosts = guarded.report["guard"]["ghost_check"];
      if (ghosts.is_object() && ghosts["measured"].get<bool>())
        std::printf("    ghosts: %d of %d regions kept the input, largest excess %.3f\n",
                    ghosts["regions_kept"].get<int>(), ghosts["regions"].get<int>(),
                    ghosts["largest_excess"].get<double>());
      if (ghosts.is_object() && ghosts["measured"].get<bool>())
        for (const auto& k : ghosts["kept"])
          std::printf("      kept %s: input %.3f, output %.3f, contrast %.1f -> %.1f\n",
                      k["rect"].dump().c_str(), k["input_correlation"].get<double>(),
                      k["output_correlation"].get<double>(), k["input_contrast"].get<double>(),
                      k["output_contrast"].get<double>());
      if (guarded.report["guard"].contains("log_consistency") &&
          guarded.report["guard"]["log_consistency"]["measured"].get<bool>()) {
        const auto& l = guarded.report["guard"]["log_consistency"];
        std::printf(
            "    log: given %.4f, best %.4f (at %+.0f ms), best other moment %.4f, median %.4f\n",
            l["cost_at_given"].get<double>(), l["best_cost"].get<double>(),
            l["best_shift_ms"].get<double>(), l["best_other_moment_cost"].get<double>(),
            l["median_cost"].get<double>());
      }
      if (c.name == "right")
        right_plain += p, right_guarded += g, ++rights;
      else
        worst_guarded = std::min(worst_guarded, g);
    }
  }
  std::printf(
      "right log: plain %+.2f dB, guarded %+.2f dB (mean over %d); worst guarded elsewhere %+.2f "
      "dB\n",
      right_plain / rights, right_guarded / rights, rights, worst_guarded);
  return 0;
}

}  // namespace
}  // namespace unshake

int main(int argc, char** argv) { return unshake::Main(argc, argv); }
