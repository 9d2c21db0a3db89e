// The guard's ghost check (rule 3, guard/ghost_check.h), measured (docs/guard.md): kodak photos
// blurred by real phone-gyro windows with the lens swinging --swing m behind the centre of
// rotation, the left quarter of the scene at --near-depth m and the rest at 3 m; restored with
// those depths ("right") and with 3 m everywhere ("one depth": the near quarter's parallax
// missed). Per photo and run: the PSNR gain over the input without the check and with it (the
// default limits), and the regions it keeps. Then, for other limits, what keeping the input in
// the regions they pick changes per region (the region's PSNR gain given up or won back).
// --shield prints the regions of the DeepGyro Shield tablet's frame 3 (docs/photo.md's command;
// no truth, so no gains).
//
//   build/bench/ghost_bench [--photos 01,02,...] [--exposure 0.08] [--noise 0.003] [--swing 0.4]
//                           [--near-depth 0.5] [--only 05] [--shield]
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "parallax_scenes.h"
#include "unshake/guard/ghost_check.h"
#include "unshake/image/image_io.h"
#include "unshake/image/metrics.h"
#include "unshake/pipeline/photo_pipeline.h"
#include "unshake/sensor/imu_readers.h"
#include "unshake/sim/simulate.h"

namespace unshake {
namespace {

struct Flags {
  bool shield = false;
  std::vector<std::string> photos = {"01", "02", "03", "04", "05", "06",
                                     "07", "08", "09", "10", "11", "12"};
  double near_depth_m = 0.5, far_depth_m = 3.0, exposure_s = 0.08, swing_m = 0.4, noise = 0.003;
  std::string only;  // run this photo of --photos alone, with its window in the list
};

Flags Parse(int argc, char** argv) {
  Flags f;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--shield") {
      f.shield = true;
      continue;
    }
    const std::string v = i + 1 < argc ? argv[++i] : "";
    if (a == "--photos") {
      f.photos.clear();
      std::stringstream s(v);
      for (std::string p; std::getline(s, p, ',');) f.photos.push_back(p);
    } else if (a == "--near-depth") {
      f.near_depth_m = std::stod(v);
    } else if (a == "--exposure") {
      f.exposure_s = std::stod(v);
    } else if (a == "--noise") {
      f.noise = std::stod(v);
    } else if (a == "--only") {
      f.only = v;
    } else if (a == "--swing") {
      f.swing_m = std::stod(v);
    } else {
      std::fprintf(stderr, "unknown flag %s\n", a.c_str());
      std::exit(2);
    }
  }
  return f;
}

struct Row {
  bool right;
  GhostRegion region;
  double gain_db;
};

// The check's regions of one restoration, with each region's PSNR gain (NaN without truth).
std::vector<Row> Regions(const std::string& run, bool right, const cv::Mat& blurred,
                         const PhotoResult& plain, const cv::Mat& sharp) {
  GhostCheckOptions measure_only;
  measure_only.limit = 2;  // nothing kept: every region's measures
  const GhostCheck check = CheckGhosts(blurred, plain.latent, plain.field, measure_only);
  const cv::Mat latent = QuantizeLikeFile(plain.latent);
  std::vector<Row> rows;
  for (const GhostRegion& g : check.regions) {
    const cv::Rect r = g.rect;
    const double gain =
        sharp.empty() ? NAN : Psnr(sharp(r), latent(r)) - Psnr(sharp(r), blurred(r));
    std::printf(
        "  %s [%d,%d,%d,%d] input %.3f output %.3f excess %.3f contrast %.1f -> %.1f gain %.2f\n",
        run.c_str(), r.x, r.y, r.width, r.height, g.input_correlation, g.output_correlation,
        Excess(g), g.input_contrast, g.output_contrast, gain);
    rows.push_back({right, g, gain});
  }
  return rows;
}

// What keeping the input where each rule picks would change, per region.
void Sweep(const std::vector<Row>& rows) {
  std::printf(
      "\nlimit,min contrast,run,regions,kept,losing kept,losing,mean change dB per region\n");
  for (double min_contrast : {0.0, 2.0}) {
    for (double limit : {0.2, 0.25, 0.3, 0.35, 0.4}) {
      for (bool right : {true, false}) {
        int all = 0, kept = 0, losing = 0, losing_kept = 0;
        double change = 0;
        for (const Row& r : rows) {
          if (r.right != right) continue;
          const bool keep = r.region.output_contrast >= min_contrast && Excess(r.region) > limit;
          ++all, kept += keep, losing += r.gain_db < 0, losing_kept += keep && r.gain_db < 0;
          if (keep) change -= r.gain_db;
        }
        std::printf("%.2f,%.1f,%s,%d,%d,%d,%d,%+.3f\n", limit, min_contrast,
                    right ? "right" : "one depth", all, kept, losing_kept, losing,
                    change / std::max(1, all));
      }
    }
  }
}

// The DeepGyro Shield tablet's frame 3 as docs/photo.md restores it.
void Shield() {
  const cv::Mat blurred = ReadShieldFrame3();
  PhotoOptions o = ShieldFrame3Options();
  o.guard.ghosts.enabled = false;
  Regions("shield frame 3", false, blurred, DeblurPhoto(blurred, ReadShieldLog(), o), {});
}

void Synthetic(const Flags& f) {
  const ImuLog log = ReadImuLog(std::string(UNSHAKE_DATA_DIR) + "/phone_gyro/gyro_train.txt");
  const double t0 = log.gyro_rad_s().t_ns.front() * 1e-9;
  std::vector<Row> all;
  double plain_sum = 0, guarded_sum = 0;
  int photos = 0;
  for (std::size_t k = 0; k < f.photos.size(); ++k) {
    if (!f.only.empty() && f.photos[k] != f.only) continue;
    const cv::Mat sharp =
        ReadImage(std::string(UNSHAKE_DATA_DIR) + "/kodak24/kodim" + f.photos[k] + ".png");
    const PhotoOptions o =
        NearQuarterOptions(sharp, k, t0, f.exposure_s, f.swing_m, f.near_depth_m, f.far_depth_m);
    SimulateOptions so;
    so.noise_sigma = f.noise;
    so.seed = k;
    const cv::Mat blurred =
        QuantizeLikeFile(SimulateBlur(sharp, PhotoMotion(log, o), o.camera, o.exposure, so));
    PhotoOptions one_depth = o;
    one_depth.translation.depth = SceneDepth::Constant(f.far_depth_m);
    for (const auto& [right, options] : {std::pair{true, o}, std::pair{false, one_depth}}) {
      PhotoOptions unchecked = options;
      unchecked.guard.ghosts.enabled = false;
      const PhotoResult plain = DeblurPhoto(blurred, log, unchecked);
      const PhotoResult guarded = DeblurPhoto(blurred, log, options);
      const double input = Psnr(sharp, blurred);
      const double p = Psnr(sharp, QuantizeLikeFile(plain.latent)) - input;
      const double g = Psnr(sharp, QuantizeLikeFile(guarded.latent)) - input;
      const std::string run = "kodim" + f.photos[k] + (right ? " right" : " one depth");
      std::printf("%s: plain %+.2f dB, guarded %+.2f dB (%s)\n", run.c_str(), p, g,
                  guarded.report["guard"]["decision"].get<std::string>().c_str());
      if (!right) plain_sum += p, guarded_sum += g, ++photos;
      const std::vector<Row> rows = Regions(run, right, blurred, plain, sharp);
      all.insert(all.end(), rows.begin(), rows.end());
    }
  }
  std::printf("one depth, mean over %d photos: plain %+.2f dB, guarded %+.2f dB\n", photos,
              plain_sum / std::max(1, photos), guarded_sum / std::max(1, photos));
  Sweep(all);
}

}  // namespace
}  // namespace unshake

int main(int argc, char** argv) {
  const unshake::Flags f = unshake::Parse(argc, argv);
  if (f.shield)
    unshake::Shield();
  else
    unshake::Synthetic(f);
  return 0;
}
