// The log check's statistics (guard/log_consistency.h, docs/guard.md): real kodak photos
// blurred by real phone-gyro windows, each scored by the spectral blur objective at the given
// time and at many other moments of the same log, for the right log and for logs of other
// moments (the window moved by --wrong-shifts seconds). Prints one row per case: the given cost
// against the other moments' costs, and the decision of the guard's rule (as configured now).
//
//   build/bench/log_check_bench [--set kodak24|bsd68] [--photos 01,02,...] [--windows N]
//                               [--wrong-shifts 3.1,7.3,...] [--patches 16] [--long-side 1024]
//                               [--restore 1]
// --restore 1 also deblurs (photo pipeline, log check off) every other moment's log that the rule
// accepts and appends its PSNR change against the blurred input (dB): what such a miss costs.
// --photos names kodak24's kodimNN or bsd68's testNNN; the default is all of the set.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "unshake/calib/blur_objective.h"
#include "unshake/guard/log_consistency.h"
#include "unshake/image/image_io.h"
#include "unshake/image/metrics.h"
#include "unshake/pipeline/photo_pipeline.h"
#include "unshake/sensor/imu_readers.h"
#include "unshake/sim/simulate.h"

namespace unshake {
namespace {

struct Flags {
  std::string set = "kodak24";
  std::vector<std::string> photos;
  int windows = 2;
  bool restore = false;
  std::vector<double> wrong_shifts_s = {3.1, 7.3, 13.9, 29.3};
  BlurObjectiveOptions objective = LogConsistencyOptions{}.objective;  // the guard's
};

std::vector<std::string> SplitList(const std::string& v) {
  std::vector<std::string> out;
  std::stringstream s(v);
  for (std::string p; std::getline(s, p, ',');) out.push_back(p);
  return out;
}

Flags Parse(int argc, char** argv) {
  Flags f;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--set") {
      f.set = v;
    } else if (a == "--photos") {
      f.photos = SplitList(v);
    } else if (a == "--windows") {
      f.windows = std::stoi(v);
    } else if (a == "--patches") {
      f.objective.patches = std::stoi(v);
    } else if (a == "--restore") {
      f.restore = v == "1";
    } else if (a == "--long-side") {
      f.objective.max_long_side_px = std::stoi(v);
    } else if (a == "--wrong-shifts") {
      f.wrong_shifts_s.clear();
      for (const std::string& s : SplitList(v)) f.wrong_shifts_s.push_back(std::stod(s));
    } else {
      std::fprintf(stderr, "unknown flag %s\n", a.c_str());
      std::exit(2);
    }
  }
  if (f.set != "kodak24" && f.set != "bsd68") {
    std::fprintf(stderr, "--set must be kodak24 or bsd68\n");
    std::exit(2);
  }
  const int count = f.set == "kodak24" ? 12 : 34;
  const bool given_photos = !f.photos.empty();
  for (int i = 1; i <= count && !given_photos; ++i) {  // the whole set
    char name[8];
    std::snprintf(name, sizeof name, f.set == "kodak24" ? "%02d" : "%03d", i);
    f.photos.push_back(name);
  }
  return f;
}

// Other moments: every 125 ms from 0.25 s to 3 s either side.
std::vector<double> DenseFarShiftsMs() {
  std::vector<double> shifts;
  for (double s = 250; s <= 3000; s += 125) shifts.push_back(s), shifts.push_back(-s);
  return shifts;
}

struct Stats {
  double given = 0, best_far = 0, median_far = 0, mad_far = 0, rank = 0;  // rank: fraction below
  std::vector<double> near;                                               // at kNearShiftsMs
};

constexpr double kNearShiftsMs[] = {-80, -40, -20, -10, 10, 20, 40, 80};

Stats FarStats(const BlurObjective& objective, const MotionParameters& given) {
  Stats s;
  s.given = objective.Cost(given);
  for (double shift_ms : kNearShiftsMs) {
    MotionParameters q = given;
    q.time_offset_ns += static_cast<int64_t>(std::llround(shift_ms * 1e6));
    s.near.push_back(objective.Cost(q));
  }
  std::vector<double> far;
  for (double shift_ms : DenseFarShiftsMs()) {
    MotionParameters q = given;
    q.time_offset_ns += static_cast<int64_t>(std::llround(shift_ms * 1e6));
    if (q.time_offset_ns < objective.MinOffsetNs() || q.time_offset_ns > objective.MaxOffsetNs())
      continue;
    const double c = objective.Cost(q);
    if (std::isfinite(c)) far.push_back(c);
  }
  std::sort(far.begin(), far.end());
  if (far.empty()) return s;
  s.best_far = far.front();
  s.median_far = far[far.size() / 2];
  std::vector<double> dev;
  for (double c : far) dev.push_back(std::fabs(c - s.median_far));
  std::sort(dev.begin(), dev.end());
  s.mad_far = dev[dev.size() / 2];
  s.rank = static_cast<double>(std::lower_bound(far.begin(), far.end(), s.given) - far.begin()) /
           far.size();
  return s;
}

int Main(int argc, char** argv) {
  const Flags f = Parse(argc, argv);
  const std::string data =
      std::getenv("UNSHAKE_DATA") ? std::getenv("UNSHAKE_DATA") : UNSHAKE_DATA_DIR;
  const ImuLog log = ReadImuLog(data + "/phone_gyro/gyro_train.txt");
  const double t0 = log.gyro_rad_s().t_ns.front() * 1e-9;
  std::printf("photo,window_s,case,given,best_far,median_far,mad_far,rank,z_mad,rule");
  for (double shift_ms : kNearShiftsMs) std::printf(",near%+.0f", shift_ms);
  std::printf("\n");
  for (std::size_t k = 0; k < f.photos.size(); ++k) {
    const std::string name = (f.set == "kodak24" ? "kodim" : "test") + f.photos[k];
    const cv::Mat sharp = ReadImage(data + "/" + f.set + "/" + name + ".png");
    Camera camera;
    camera.width = sharp.cols, camera.height = sharp.rows, camera.fx = camera.fy = 600;
    camera.cx = (sharp.cols - 1) / 2.0, camera.cy = (sharp.rows - 1) / 2.0;
    camera.readout_ns = SecondsToNs(0.02);
    for (int w = 0; w < f.windows; ++w) {
      const double at = 20 + std::fmod(23.7 * k + 61.3 * w, 150.0);
      const Exposure e{SecondsToNs(t0 + at), SecondsToNs(0.06), camera.readout_ns};
      const CameraMotion motion = CameraMotion::FromGyro(log, e.start_ns, e.end_ns(), {});
      SimulateOptions so;
      so.noise_sigma = 0.003;
      so.seed = k * 7 + w;
      const cv::Mat blurred = QuantizeLikeFile(SimulateBlur(sharp, motion, camera, e, so));
      std::vector<double> shifts_s = {0};
      shifts_s.insert(shifts_s.end(), f.wrong_shifts_s.begin(), f.wrong_shifts_s.end());
      for (double shift_s : shifts_s) {
        Exposure given = e;
        given.start_ns += SecondsToNs(shift_s);
        const BlurObjective objective(blurred, log, camera, given, f.objective);
        if (objective.patches() == 0) continue;
        MotionParameters p;
        p.readout_ns = given.readout_ns;
        const Stats s = FarStats(objective, p);
        LogConsistencyOptions check;
        check.objective = f.objective;
        const LogConsistency rule =
            CheckLogConsistency(blurred, log, camera, given, Eigen::Vector3d::Zero(), check);
        std::printf("%s,%.1f,%s,%.5f,%.5f,%.5f,%.5f,%.3f,%.2f,%s", name.c_str(), at,
                    shift_s == 0 ? "right" : ("wrong" + std::to_string(shift_s)).c_str(), s.given,
                    s.best_far, s.median_far, s.mad_far, s.rank,
                    (s.given - s.median_far) / std::max(1e-12, s.mad_far),
                    rule.consistent ? "consistent" : "inconsistent");
        for (double c : s.near) std::printf(",%.5f", c);
        if (f.restore && shift_s != 0 && rule.consistent) {
          PhotoOptions o;
          o.camera = camera;
          o.exposure = given;
          o.guard.check_log = false;
          try {
            const PhotoResult r = DeblurPhoto(blurred, log, o);
            std::printf(",restored %+.2f dB",
                        Psnr(sharp, QuantizeLikeFile(r.latent)) - Psnr(sharp, blurred));
          } catch (const std::invalid_argument&) {
            std::printf(",not restored (the log does not cover the exposure)");
          }
        }
        std::printf("\n");
        std::fflush(stdout);
      }
    }
  }
  return 0;
}

}  // namespace
}  // namespace unshake

int main(int argc, char** argv) { return unshake::Main(argc, argv); }
