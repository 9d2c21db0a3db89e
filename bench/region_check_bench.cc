// A per-region check of the kernels, measured (docs/guard.md, "Measured and dropped"): in each
// region of the input, which scale of the region's kernel best explains its blur, by the Wiener
// deconvolution's gradient sparsity and by the spectral likelihood (calib/blur_objective.h).
// A near object whose parallax the kernels miss blurs longer than its kernel, so the question
// is whether regions that ask for a longer kernel are the ones deblurring makes worse.
//
// Cases: kodak photos blurred by real phone-gyro windows with the lens swinging --swing m
// behind the centre of rotation, the left quarter of the scene at --near-depth m and the rest at
// 3 m; restored with those depths ("right") and with 3 m everywhere ("one depth", the near
// quarter's parallax missed). Prints a row per region (its kernel's best scale and margin by
// both measures, and the region's PSNR gain over the input), then, for rules that would keep
// the input where a region asks for a longer kernel, what that would change.
// --shield prints the rows of the DeepGyro Shield tablet's frame 3 (docs/photo.md), no gains.
//
//   build/bench/region_check_bench [--photos 01,02,...] [--exposure 0.08] [--swing 0.4]
//                                  [--near-depth 0.5] [--shield]
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "parallax_scenes.h"
#include "unshake/calib/blur_objective.h"
#include "unshake/image/image_io.h"
#include "unshake/image/metrics.h"
#include "unshake/pipeline/photo_pipeline.h"
#include "unshake/restore/noise.h"
#include "unshake/sensor/imu_readers.h"
#include "unshake/sim/simulate.h"

namespace unshake {
namespace {

struct Flags {
  bool shield = false;
  std::vector<std::string> photos = {"01", "02", "03", "04", "05", "06",
                                     "07", "08", "09", "10", "11", "12"};
  double near_depth_m = 0.5, far_depth_m = 3.0, exposure_s = 0.08, swing_m = 0.4;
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
    } else if (a == "--swing") {
      f.swing_m = std::stod(v);
    } else {
      std::fprintf(stderr, "unknown flag %s\n", a.c_str());
      std::exit(2);
    }
  }
  return f;
}

const std::vector<double> kScales = {0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.25, 1.4, 1.6, 1.8};
constexpr int kUnitScale = 4;

// `full` cropped to its support, scaled by `s` about its centroid, normalized.
cv::Mat ScaledKernel(const cv::Mat& full, double s) {
  cv::Mat support;
  cv::compare(full, 1e-6, support, cv::CMP_GT);
  const cv::Mat kernel = full(cv::boundingRect(support));
  const cv::Moments m = cv::moments(kernel);
  const double cx = m.m10 / m.m00, cy = m.m01 / m.m00;
  const int w = 2 * static_cast<int>(std::ceil(std::max(cx, kernel.cols - cx) * s)) + 3;
  const int h = 2 * static_cast<int>(std::ceil(std::max(cy, kernel.rows - cy) * s)) + 3;
  const cv::Mat a = (cv::Mat_<double>(2, 3) << s, 0, w / 2 - s * cx, 0, s, h / 2 - s * cy);
  cv::Mat out;
  cv::warpAffine(kernel, out, a, cv::Size(w, h), cv::INTER_LINEAR, cv::BORDER_CONSTANT, 0);
  out = cv::max(out, 0);
  return out / cv::sum(out)[0];
}

// The kernel of the tile holding full-resolution point (x, y), shrunk to the working scale.
cv::Mat WorkingKernel(const KernelField& field, double x, double y, double scale) {
  const int tx =
      std::clamp(static_cast<int>(x * field.tiles_x() / field.width()), 0, field.tiles_x() - 1);
  const int ty =
      std::clamp(static_cast<int>(y * field.tiles_y() / field.height()), 0, field.tiles_y() - 1);
  const cv::Mat& k = field.kernel(tx, ty);
  if (scale >= 1) return k;
  cv::Mat out;
  const int w = std::max(3, static_cast<int>(std::lround(k.cols * scale)) | 1);
  const int h = std::max(3, static_cast<int>(std::lround(k.rows * scale)) | 1);
  cv::resize(k, out, cv::Size(w, h), 0, 0, cv::INTER_AREA);
  return out / cv::sum(out)[0];
}

struct ScaleFit {
  double scale = 1, margin = 0;  // the best scale, and how much lower its cost is than 1's
};

ScaleFit FitScale(const cv::Mat& patch, const cv::Mat& kernel, BlurMeasure measure, double sigma) {
  std::vector<double> cost;
  for (double s : kScales)
    cost.push_back(PatchBlurCost(patch, ScaledKernel(kernel, s), measure, sigma));
  const auto best = std::min_element(cost.begin(), cost.end()) - cost.begin();
  return {kScales[best], cost[kUnitScale] - cost[best]};
}

struct Region {
  std::string run;
  ScaleFit sparsity, likelihood;
  double gain_db = NAN;
};

// The regions (half-overlapping patches of the working photo) of one restoration.
std::vector<Region> Regions(const std::string& run, const cv::Mat& blurred,
                            const KernelField& field, const cv::Mat& latent, const cv::Mat& sharp) {
  const double scale = std::min(1.0, 1024.0 / std::max(blurred.cols, blurred.rows));
  cv::Mat grey, work;
  cv::cvtColor(blurred, grey, cv::COLOR_BGR2GRAY);
  cv::resize(grey, work, cv::Size(), scale, scale, cv::INTER_AREA);
  const double sigma = std::max(1e-3, EstimateNoiseSigma(work));
  const double blur = PredictedBlurPx(field) * scale;
  const int patch = std::min(256, std::max(128, 2 * static_cast<int>(std::ceil(1.25 * blur))));
  std::vector<Region> regions;
  for (int y = 0; y + patch <= work.rows; y += patch / 2) {
    for (int x = 0; x + patch <= work.cols; x += patch / 2) {
      const cv::Mat p = work(cv::Rect(x, y, patch, patch)).clone();
      const cv::Mat k =
          WorkingKernel(field, (x + patch / 2.0) / scale, (y + patch / 2.0) / scale, scale);
      Region r{run, FitScale(p, k, BlurMeasure::kDeconvSparsity, sigma),
               FitScale(p, k, BlurMeasure::kSpectralLikelihood, sigma)};
      const cv::Rect full = cv::Rect(cvRound(x / scale), cvRound(y / scale), cvRound(patch / scale),
                                     cvRound(patch / scale)) &
                            cv::Rect(0, 0, blurred.cols, blurred.rows);
      if (!sharp.empty())
        r.gain_db = Psnr(sharp(full), latent(full)) - Psnr(sharp(full), blurred(full));
      std::printf("%s,%d,%d,%.2f,%.4f,%.2f,%.4f,%.3f\n", run.c_str(), full.x, full.y,
                  r.sparsity.scale, r.sparsity.margin, r.likelihood.scale, r.likelihood.margin,
                  r.gain_db);
      regions.push_back(r);
    }
  }
  return regions;
}

// What keeping the input where a region asks for a longer kernel (by sparsity, and by the
// likelihood at least `min_likelihood_scale`) would change, per kind of run.
void Summary(const std::vector<Region>& regions) {
  std::printf(
      "\nrule (keep the input where ...),run,regions,kept,losing regions kept,"
      "losing regions,mean change dB per region\n");
  for (double min_margin : {0.005, 0.02}) {
    for (double min_likelihood_scale : {0.0, 1.25}) {
      for (const std::string kind : {"right", "one depth"}) {
        int all = 0, kept = 0, losing = 0, losing_kept = 0;
        double change = 0;
        for (const Region& r : regions) {
          if (r.run.find(kind) == std::string::npos) continue;
          const bool keep = r.sparsity.scale >= 1.25 && r.sparsity.margin >= min_margin &&
                            r.likelihood.scale >= min_likelihood_scale;
          ++all, kept += keep, losing += r.gain_db < 0, losing_kept += keep && r.gain_db < 0;
          if (keep) change -= r.gain_db;
        }
        std::printf("sparsity >= 1.25 by %.3f and likelihood >= %.2f,%s,%d,%d,%d,%d,%+.3f\n",
                    min_margin, min_likelihood_scale, kind.c_str(), all, kept, losing_kept, losing,
                    change / std::max(1, all));
      }
    }
  }
}

// The DeepGyro Shield tablet's frame 3 (its kernel field; nothing is restored).
void Shield() {
  const cv::Mat blurred = ReadShieldFrame3();
  Regions("shield frame 3", blurred, PhotoKernelField(ReadShieldLog(), ShieldFrame3Options()), {},
          {});
}

void Synthetic(const Flags& f) {
  const ImuLog log = ReadImuLog(std::string(UNSHAKE_DATA_DIR) + "/phone_gyro/gyro_train.txt");
  const double t0 = log.gyro_rad_s().t_ns.front() * 1e-9;
  std::vector<Region> all;
  for (std::size_t k = 0; k < f.photos.size(); ++k) {
    const cv::Mat sharp =
        ReadImage(std::string(UNSHAKE_DATA_DIR) + "/kodak24/kodim" + f.photos[k] + ".png");
    const PhotoOptions o =
        NearQuarterOptions(sharp, k, t0, f.exposure_s, f.swing_m, f.near_depth_m, f.far_depth_m);
    SimulateOptions so;
    so.noise_sigma = 0.003;
    so.seed = k;
    const cv::Mat blurred =
        QuantizeLikeFile(SimulateBlur(sharp, PhotoMotion(log, o), o.camera, o.exposure, so));
    PhotoOptions one_depth = o;
    one_depth.translation.depth = SceneDepth::Constant(f.far_depth_m);
    for (const auto& [run, options] : {std::pair{"right", o}, std::pair{"one depth", one_depth}}) {
      const PhotoResult r = DeblurPhoto(blurred, log, options);
      const std::vector<Region> regions = Regions("kodim" + f.photos[k] + " " + run, blurred,
                                                  r.field, QuantizeLikeFile(r.latent), sharp);
      all.insert(all.end(), regions.begin(), regions.end());
    }
  }
  Summary(all);
}

}  // namespace
}  // namespace unshake

int main(int argc, char** argv) {
  const unshake::Flags f = unshake::Parse(argc, argv);
  std::printf(
      "run,x,y,sparsity_scale,sparsity_margin,likelihood_scale,likelihood_margin,"
      "gain_db\n");
  if (f.shield)
    unshake::Shield();
  else
    unshake::Synthetic(f);
  return 0;
}
