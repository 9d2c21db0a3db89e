// unshake calibrate: fx (fy, cx, cy) and the IMU-to-camera axes from a series of photos and the
// gyro log recorded while they were taken (calib/camera_calibration.h, docs/intrinsics.md).
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>

#include "unshake/calib/camera_calibration.h"
#include "unshake/calib/photo_timestamps.h"
#include "unshake/exe/commands.h"
#include "unshake/exe/common.h"
#include "unshake/image/image_io.h"
#include "unshake/sensor/imu_readers.h"
#include "unshake/sensor/time_values.h"
#include "unshake/util/atomic_file.h"
#include "unshake/util/errors.h"

namespace unshake::cli {

namespace {
struct CalibrateArgs {
  std::vector<std::string> photos;
  std::string imu, imu_format = "auto", timestamps, camera, output;
  double time_offset_s = NAN;
  double min_rotation_deg = CameraCalibrationOptions{}.min_rotation_deg;
  bool fit_fy = false, fit_principal_point = false;
  // The ± range of the time offset search; 0 = use the given offset. On by default: with a
  // shaky hand a 10 ms error moves fx by ~10% (docs/intrinsics.md).
  double fit_time_offset_s = 0.15;
};

nlohmann::json Matrix(const Eigen::Matrix3d& m) {
  nlohmann::json j = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) j.push_back({m(r, 0), m(r, 1), m(r, 2)});
  return j;
}

nlohmann::json Describe(const CameraCalibrationSummary& s) {
  nlohmann::json candidates = nlohmann::json::array();
  for (const AxisCandidate& c : s.candidates) {
    candidates.push_back({{"imu_to_camera", Matrix(c.cam_from_imu)},
                          {"fx", c.fx},
                          {"fy", c.fy},
                          {"cx", c.cx},
                          {"cy", c.cy},
                          {"median_error_px", c.median_error_px},
                          {"rms_inlier_error_px", c.rms_inlier_error_px},
                          {"inlier_fraction", c.inlier_fraction},
                          {"iterations", c.iterations}});
  }
  nlohmann::json curve = nlohmann::json::array();
  for (const auto& [o, e] : s.time_offset_curve) curve.push_back({o, e});
  nlohmann::json out = {
      {"photos", s.photos},
      {"pairs", s.pairs},
      {"pairs_used", s.pairs_used},
      {"matches", s.matches},
      {"rotation_spread_deg",
       {s.rotation_spread_deg[0], s.rotation_spread_deg[1], s.rotation_spread_deg[2]}},
      {"max_pair_rotation_deg", s.max_pair_rotation_deg},
      {"median_error_px", s.candidates.front().median_error_px},
      {"margin", s.margin},
      {"seconds", s.seconds},
      {"time_offset_s", s.time_offset_s},
      {"candidates", candidates}};
  if (!curve.empty()) out["time_offset_curve"] = curve;  // [offset s, best median px]
  return out;
}

void RunCalibrate(const CalibrateArgs& a) {
  Require(a.photos.size() >= 2, "calibrate needs at least two photos");
  std::vector<std::filesystem::path> photos(a.photos.begin(), a.photos.end());
  CheckOutput(a.output, {a.imu, a.timestamps, a.camera});
  for (const auto& p : photos) RequireDistinct(p, a.output);
  const std::vector<int64_t> times = ReadPhotoTimestamps(a.timestamps, photos);
  const ImuLog log = ReadImuLog(a.imu, ParseImuFormat(a.imu_format));
  cv::Mat first = ReadImage(photos[0]);
  Camera initial;
  if (!a.camera.empty()) {
    initial = ReadCameraJson(a.camera);
  } else {  // square pixels, centred principal point; fx is only a placeholder
    initial.width = first.cols;
    initial.height = first.rows;
    initial.fx = initial.fy = first.cols;
    initial.cx = (first.cols - 1) / 2.0;
    initial.cy = (first.rows - 1) / 2.0;
  }
  if (!std::isnan(a.time_offset_s)) {
    initial.time_offset_ns = CheckedSecondsToNs(a.time_offset_s, "--time-offset");
  }
  CameraCalibrationOptions options;
  options.fit_fy = a.fit_fy;
  options.fit_principal_point = a.fit_principal_point;
  options.min_rotation_deg = a.min_rotation_deg;
  Require(a.fit_time_offset_s >= 0 && a.fit_time_offset_s <= 3600,
          "--fit-time-offset must be a non-negative range in seconds");
  options.fit_time_offset = a.fit_time_offset_s > 0;
  if (options.fit_time_offset) options.time_offset_range_ns = SecondsToNs(a.fit_time_offset_s);
  auto load = [&](int k) -> cv::Mat {
    if (k == 0) return std::move(first);
    return ReadImage(photos[k]);
  };
  try {
    const CameraCalibrationResult r =
        CalibrateCameraFromPhotos(load, times, log, initial, options, TerminalProgress());
    EndProgress();
    nlohmann::json out = CameraToJson(r.camera);
    out["calibration"] = Describe(r.summary);
    WriteJson(a.output, out);
    if (CurrentProgressMode() == ProgressMode::kJson) {  // stdout: JSON lines only
      std::printf("%s\n", nlohmann::json{{"summary", r.summary.BriefReport()}}.dump().c_str());
    } else {
      std::printf("%s\n", r.summary.BriefReport().c_str());
    }
    if (r.summary.margin < 2) {
      std::fprintf(stderr,
                   "unshake: warning: the axes are uncertain: the next permutation fits almost "
                   "as well (margin %.2fx); turn the camera more, about two axes\n",
                   r.summary.margin);
    }
  } catch (...) {
    EndProgress();
    throw;
  }
}
}  // namespace

void AddCalibrateCommand(CLI::App& app) {
  auto args = std::make_shared<CalibrateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "calibrate",
      "fx (and fy, cx, cy) and the IMU-to-camera axes from ~10-20 overlapping photos taken while "
      "the gyro logged, turning the camera between shots (docs/intrinsics.md)");
  cmd->add_option("PHOTO", args->photos, "the photos, in the order they were taken")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--imu", args->imu, "IMU log (CSV, .gcsv, GoPro .mp4, Android imu.txt, ...)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--imu-format", args->imu_format, "auto, csv, android, tsv, lai, gcsv, gpmf");
  cmd->add_option("--timestamps", args->timestamps,
                  "CSV, one line per photo: PHOTO,t or t (seconds on the camera clock, the "
                  "middle of the exposure; PHOTO = path, file name or 0-based index; '#' "
                  "comments, optional header)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", args->output,
                  "the camera JSON; its \"calibration\" field holds the residuals of all 24 "
                  "axis permutations")
      ->required();
  cmd->add_option("--camera", args->camera,
                  "initial camera JSON: the photos' size, cx, cy, time offset and readout "
                  "(default: centred, no offset)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--time-offset", args->time_offset_s,
                  "camera_time - imu_time, seconds (overrides the camera)");
  cmd->add_flag("--fit-fy", args->fit_fy, "fit fy too (default: fy/fx as in the camera, 1)");
  cmd->add_flag("--fit-principal-point", args->fit_principal_point, "fit cx, cy too");
  cmd->add_option("--fit-time-offset", args->fit_time_offset_s,
                  "search the time offset within +- this many seconds of the given one (0: "
                  "trust the given offset)")
      ->capture_default_str();
  cmd->add_option("--min-rotation", args->min_rotation_deg,
                  "refuse unless the camera turns this much (RMS degrees) about two axes "
                  "between the photos")
      ->capture_default_str();
  AddProgressOption(*cmd);
  cmd->callback([args] { RunCalibrate(*args); });
}

}  // namespace unshake::cli
