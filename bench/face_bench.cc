// Face-adaptive deblurring (docs/faces.md): photos with faces blurred by real phone-gyro
// windows (sim/simulate.h) over a spread of exposures, noise levels and log offsets, and, per
// face, the full restoration against the gentle one (face_adaptive.h), in sRGB PSNR and SSIM
// over the face found in the sharp photo. --train fits the face classifier (cv::ml logistic
// regression) on the cases of --train-photos and prints its weights; the table's "chosen"
// column scores the classifier in the build on the --photos cases.
//
//   build/bench/face_bench [--photos LIST] [--train] [--train-photos LIST] [--gentle-noise S]
//                          [--sharpen A] [--offsets-ms LIST] [--noises LIST]
// LIST: comma-separated paths under the data folder.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <opencv2/imgproc.hpp>
#include <opencv2/ml.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "unshake/image/color.h"
#include "unshake/image/image_io.h"
#include "unshake/image/metrics.h"
#include "unshake/pipeline/face_adaptive.h"
#include "unshake/pipeline/photo_pipeline.h"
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

std::vector<double> SplitNumbers(const std::string& v) {
  std::vector<double> out;
  for (const std::string& p : SplitList(v)) out.push_back(std::stod(p));
  return out;
}

struct Flags {
  std::vector<std::string> photos = {"demo_images/astronaut.png", "kodak24/kodim04.png"};
  std::vector<std::string> train_photos = {"bsd68/test003.png", "bsd68/test012.png"};
  bool train = false;
  std::vector<double> offsets_ms = {0, 20, 40};
  std::vector<double> noises = {0.003, 0.02};
  std::vector<double> scales = {1.0, 0.6};
  FaceAdaptiveOptions faces;
};

Flags Parse(int argc, char** argv) {
  Flags f;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--train") {
      f.train = true;
      continue;
    }
    const std::string v = i + 1 < argc ? argv[++i] : "";
    if (a == "--photos") {
      f.photos = SplitList(v);
    } else if (a == "--train-photos") {
      f.train_photos = SplitList(v);
    } else if (a == "--gentle-noise") {
      f.faces.gentle_noise_scale = std::stod(v);
    } else if (a == "--sharpen") {
      f.faces.sharpen_amount = std::stod(v);
    } else if (a == "--offsets-ms") {
      f.offsets_ms = SplitNumbers(v);
    } else if (a == "--noises") {
      f.noises = SplitNumbers(v);
    } else if (a == "--scales") {
      f.scales = SplitNumbers(v);
    } else {
      std::fprintf(stderr, "unknown flag %s\n", a.c_str());
      std::exit(2);
    }
  }
  return f;
}

cv::Mat SrgbRegion(const cv::Mat& linear, const cv::Rect& box) {
  cv::Mat clipped = cv::max(cv::min(linear(box), 1.0), 0.0);
  return LinearToSrgb(clipped);
}

struct FaceRow {
  FaceFeatures features;
  double input_db, full_db, gentle_db, chosen_db;
  double input_ssim, full_ssim, chosen_ssim;
  bool gentle_better;
};

struct Case {
  double start_s, exposure_s, noise, offset_ms, scale;
};

// One photo through one case: every face found in the sharp photo and in the deblurred one.
std::vector<FaceRow> RunCase(const cv::Mat& sharp_full, const ImuLog& log, double t0, const Case& c,
                             int seed, const FaceAdaptiveOptions& face_options) {
  cv::Mat sharp;
  cv::resize(sharp_full, sharp, cv::Size(), c.scale, c.scale, cv::INTER_AREA);
  Camera camera;
  camera.width = sharp.cols, camera.height = sharp.rows, camera.fx = camera.fy = 1.2 * sharp.cols;
  camera.cx = (sharp.cols - 1) / 2.0, camera.cy = (sharp.rows - 1) / 2.0;
  camera.readout_ns = SecondsToNs(0.02);
  Exposure e{SecondsToNs(t0 + c.start_s), SecondsToNs(c.exposure_s), camera.readout_ns};
  const CameraMotion motion = CameraMotion::FromGyro(log, e.start_ns, e.end_ns(), {});
  SimulateOptions so;
  so.noise_sigma = c.noise;
  so.seed = seed;
  const cv::Mat blurred = QuantizeLikeFile(SimulateBlur(sharp, motion, camera, e, so));
  PhotoOptions o;
  o.camera = camera;
  o.exposure = e;
  o.exposure.start_ns +=
      SecondsToNs(c.offset_ms * 1e-3);  // a log slightly off: kernels a bit wrong
  o.guard.check_log = false;
  o.faces.enabled = false;
  const PhotoResult full = DeblurPhoto(blurred, log, o);
  const FaceAdaptiveResult adapted =
      AdaptFaces(blurred, full.latent, DetectFaces(blurred, face_options.detection), full.field,
                 full.deconv.noise_sigma, face_options);
  const cv::Mat gentle =
      GentleRestoration(blurred, full.field, full.deconv.noise_sigma, face_options);
  std::vector<FaceRow> rows;
  for (const Face& truth : DetectFaces(sharp)) {
    const cv::Rect& b = truth.box_px;
    const FaceOutcome* found = nullptr;
    for (const FaceOutcome& a : adapted.faces) {
      if ((a.face.box_px & b).area() > 0.3 * b.area()) found = &a;
    }
    const cv::Mat s = SrgbRegion(sharp, b);
    FaceRow r;
    r.features =
        found ? found->features : MeasureFace(blurred, full.latent, b, 0, full.deconv.noise_sigma);
    r.input_db = Psnr(s, SrgbRegion(blurred, b));
    r.full_db = Psnr(s, SrgbRegion(full.latent, b));
    r.gentle_db = Psnr(s, SrgbRegion(gentle, b));
    r.chosen_db = Psnr(s, SrgbRegion(adapted.latent, b));
    r.input_ssim = Ssim(s, SrgbRegion(blurred, b));
    r.full_ssim = Ssim(s, SrgbRegion(full.latent, b));
    r.chosen_ssim = Ssim(s, SrgbRegion(adapted.latent, b));
    r.gentle_better = r.gentle_db > r.full_db;
    std::printf(
        "%5.2f %4.0fms %5.3f %3.0fms %s %6.1fpx | %6.2f %+6.2f %+6.2f %+6.2f | ssim %.3f %.3f %.3f "
        "| p %.2f%s\n",
        c.scale, c.exposure_s * 1e3, c.noise, c.offset_ms, found ? "found" : "MISS ",
        r.features.blur_px, r.input_db, r.full_db - r.input_db, r.gentle_db - r.input_db,
        r.chosen_db - r.input_db, r.input_ssim, r.full_ssim, r.chosen_ssim,
        found ? found->gentle_probability : -1.0, found && found->gentle ? " gentle" : "");
    rows.push_back(r);
  }
  return rows;
}

std::vector<FaceRow> RunPhotos(const std::vector<std::string>& photos, const Flags& f,
                               const std::string& data) {
  const ImuLog log = ReadImuLog(data + "/phone_gyro/gyro_train.txt");
  const double t0 = log.gyro_rad_s().t_ns.front() * 1e-9;
  std::vector<FaceRow> rows;
  int seed = 0;
  for (const std::string& p : photos) {
    const cv::Mat sharp = ReadImage(data + "/" + p);
    std::printf(
        "%s\nscale  exp  noise  off  face    blur  |  input   full gentle chosen | ssim in full "
        "chosen\n",
        p.c_str());
    for (double scale : f.scales) {
      for (double noise : f.noises) {
        for (double offset : f.offsets_ms) {
          for (double exposure : {0.05, 0.1}) {
            const Case c{20 + std::fmod(31.3 * seed, 150.0), exposure, noise, offset, scale};
            for (FaceRow& r : RunCase(sharp, log, t0, c, seed, f.faces)) rows.push_back(r);
            ++seed;
          }
        }
      }
    }
  }
  return rows;
}

void Summarize(const char* name, const std::vector<FaceRow>& rows) {
  double full = 0, gentle = 0, chosen = 0, best = 0, ssim_loss = 0;
  int gentle_wins = 0;
  for (const FaceRow& r : rows) {
    full += r.full_db - r.input_db, gentle += r.gentle_db - r.input_db,
        chosen += r.chosen_db - r.input_db;
    best += std::max(r.full_db, r.gentle_db) - r.input_db;
    ssim_loss += std::min(0.0, r.chosen_ssim - r.full_ssim);
    gentle_wins += r.gentle_better;
  }
  const double n = std::max<std::size_t>(rows.size(), 1);
  std::printf(
      "%s: %zu faces, mean gain full %+.2f, gentle %+.2f, chosen %+.2f, oracle %+.2f dB; gentle "
      "better on %d; SSIM lost by choosing %.4f\n",
      name, rows.size(), full / n, gentle / n, chosen / n, best / n, gentle_wins, ssim_loss / n);
}

// Logistic regression on standardized features; prints the weights as face_classifier.cc holds
// them.
void Train(const std::vector<FaceRow>& rows) {
  const int n = static_cast<int>(rows.size()), d = FaceFeatures::kCount;
  cv::Mat x(n, d, CV_32F), y(n, 1, CV_32F);
  for (int i = 0; i < n; ++i) {
    const std::vector<double> v = rows[i].features.AsVector();
    for (int j = 0; j < d; ++j) x.at<float>(i, j) = static_cast<float>(v[j]);
    y.at<float>(i) = rows[i].gentle_better ? 1.f : 0.f;
  }
  cv::Mat mean, stddev;
  std::vector<double> means(d), scales(d);
  for (int j = 0; j < d; ++j) {
    cv::Scalar m, s;
    cv::meanStdDev(x.col(j), m, s);
    means[j] = m[0], scales[j] = s[0] > 0 ? s[0] : 1;
    x.col(j) = (x.col(j) - m[0]) / scales[j];
  }
  cv::Ptr<cv::ml::LogisticRegression> lr = cv::ml::LogisticRegression::create();
  lr->setLearningRate(1.0);
  lr->setIterations(20000);
  lr->setRegularization(cv::ml::LogisticRegression::REG_DISABLE);
  lr->setTrainMethod(cv::ml::LogisticRegression::BATCH);
  lr->train(x, cv::ml::ROW_SAMPLE, y);
  cv::Mat predicted;
  lr->predict(x, predicted);
  int right = 0;
  for (int i = 0; i < n; ++i) right += (predicted.at<int>(i) == 1) == (y.at<float>(i) > 0.5f);
  std::printf("training accuracy %d/%d\n", right, n);
  const cv::Mat w = lr->get_learnt_thetas();  // 1 × (d + 1): bias first
  std::printf("trained on %d faces (%d gentle better):\n  c.bias = %.4f;\n", n,
              static_cast<int>(cv::sum(y)[0]), w.at<float>(0));
  auto print = [&](const char* name, const std::vector<double>& v) {
    std::printf("  c.%s = {", name);
    for (int j = 0; j < d; ++j) std::printf("%s%.5g", j ? ", " : "", v[j]);
    std::printf("};\n");
  };
  std::vector<double> weights(d);
  for (int j = 0; j < d; ++j) weights[j] = w.at<float>(j + 1);
  print("mean", means);
  print("scale", scales);
  print("weights", weights);
}

int Main(int argc, char** argv) {
  const Flags f = Parse(argc, argv);
  const std::string data =
      std::getenv("UNSHAKE_DATA") ? std::getenv("UNSHAKE_DATA") : UNSHAKE_DATA_DIR;
  if (f.train) {
    const std::vector<FaceRow> rows = RunPhotos(f.train_photos, f, data);
    Summarize("train", rows);
    Train(rows);
  }
  const std::vector<FaceRow> rows = RunPhotos(f.photos, f, data);
  Summarize("test", rows);
  return 0;
}

}  // namespace
}  // namespace unshake

int main(int argc, char** argv) { return unshake::Main(argc, argv); }
