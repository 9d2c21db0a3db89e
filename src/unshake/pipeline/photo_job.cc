#include "unshake/pipeline/photo_job.h"

#include <fstream>

#include "unshake/image/image_io.h"
#include "unshake/image/photo_metadata.h"
#include "unshake/pipeline/photo_output.h"
#include "unshake/pipeline/photo_pipeline.h"
#include "unshake/sensor/imu_readers.h"
#include "unshake/util/atomic_file.h"
#include "unshake/util/errors.h"

namespace unshake {

namespace fs = std::filesystem;

void PhotoJob::Validate() const {
  Require(!input.empty() && !output.empty() && !imu.empty() && !camera.empty(),
          "a photo job needs input, output, imu and camera");
  for (const fs::path& in : {input, imu, camera}) {
    if (!fs::is_regular_file(in)) throw IoError(in.string(), "no such file");
  }
  for (const fs::path& out : Outputs()) {
    for (const fs::path& in : {input, imu, camera}) RequireDistinct(in, out);
    const fs::path parent = out.has_parent_path() ? out.parent_path() : fs::path(".");
    if (!fs::is_directory(parent)) throw IoError(out.string(), "folder does not exist");
  }
  Require(report.empty() || report != output, "report and output must be different files");
  Require(std::isfinite(exposure_start_s), "exposure_start must be a finite number of seconds");
  Require(std::isnan(exposure_s) || (exposure_s > 0 && exposure_s <= 60),
          "exposure must be in (0, 60] s");
  Require(std::isnan(readout_s) || (std::isfinite(readout_s) && readout_s >= 0),
          "readout must be finite and not negative");
  Require(std::isnan(time_offset_s) || std::isfinite(time_offset_s), "time_offset must be finite");
  Require(noise < 0 || std::isfinite(noise), "noise must be finite");
  Require(gyro_bias_rad_s.empty() ||
              (gyro_bias_rad_s.size() == 3 && std::isfinite(gyro_bias_rad_s[0]) &&
               std::isfinite(gyro_bias_rad_s[1]) && std::isfinite(gyro_bias_rad_s[2])),
          "gyro_bias needs three finite numbers BX,BY,BZ");
}

std::vector<fs::path> PhotoJob::Outputs() const {
  std::vector<fs::path> outs{output};
  if (!report.empty()) outs.push_back(report);
  return outs;
}

bool PhotoJob::Complete() const {
  for (const fs::path& out : Outputs()) {
    if (!fs::exists(out)) return false;
  }
  return true;
}

namespace {

// The camera with the job's overrides, and the exposure (its time from EXIF when not given).
PhotoOptions JobOptions(const PhotoJob& job, std::string* exposure_source) {
  PhotoOptions options;
  Camera camera = ReadCameraJson(job.camera);
  if (!std::isnan(job.readout_s)) camera.readout_ns = SecondsToNs(job.readout_s);
  if (!std::isnan(job.time_offset_s)) camera.time_offset_ns = SecondsToNs(job.time_offset_s);
  double exposure_s = job.exposure_s;
  *exposure_source = "exposure";
  if (std::isnan(exposure_s)) {
    const PhotoMetadata metadata = ReadPhotoMetadata(job.input);
    Require(metadata.exposure_s.has_value(),
            "exposure is needed: " + job.input.string() + " has no EXIF ExposureTime");
    exposure_s = *metadata.exposure_s;
    *exposure_source = "EXIF ExposureTime";
  }
  options.camera = camera;
  options.exposure.start_ns = SecondsToNs(job.exposure_start_s);
  options.exposure.duration_ns = SecondsToNs(exposure_s);
  options.exposure.readout_ns = camera.readout_ns;
  options.deconv.method = ParseDeconvMethod(job.method);
  options.deconv.noise_sigma = job.noise;
  options.deconv.forward_model = ParseForwardModel(job.forward_model);
  if (!job.gyro_bias_rad_s.empty()) {
    options.gyro_bias_rad_s =
        Eigen::Vector3d(job.gyro_bias_rad_s[0], job.gyro_bias_rad_s[1], job.gyro_bias_rad_s[2]);
  }
  options.refine = job.refine;
  options.guard.enabled = !job.no_guard;
  options.calibrate = !job.calibrate.empty();
  if (options.calibrate) {
    options.calibration.targets =
        CalibrationTargets::Parse(job.calibrate == "default" ? "" : job.calibrate);
  }
  return options;
}

}  // namespace

PhotoJobResult RunPhotoJob(const PhotoJob& job) {
  job.Validate();
  std::string exposure_source;
  PhotoOptions options = JobOptions(job, &exposure_source);
  const ImuLog log = ReadImuLog(job.imu, ParseImuFormat(job.imu_format));
  const cv::Mat blurred = ReadImage(job.input, job.linear);
  std::string scaled;
  options.camera = CameraForImage(options.camera, blurred.cols, blurred.rows, &scaled);
  PhotoResult deblurred = DeblurPhoto(blurred, log, options);
  PhotoJobResult result{std::move(deblurred.report), std::move(deblurred.warnings)};
  if (!scaled.empty()) {
    result.warnings.push_back(scaled);
    result.report["warnings"].push_back(scaled);
  }
  WriteAtomically(job.output, [&](const fs::path& temp) {
    const std::string warning = WritePhotoResult(job.input, temp, deblurred, job.linear);
    if (warning.empty()) return;
    result.warnings.push_back(warning);
    result.report["warnings"].push_back(warning);
  });
  result.report["input"] = job.input.string();
  result.report["output"] = job.output.string();
  result.report["timing"] = {{"exposure_s", options.exposure.duration_ns * 1e-9},
                             {"exposure_source", exposure_source}};
  if (!job.report.empty()) {
    WriteAtomically(job.report, [&](const fs::path& temp) {
      std::ofstream out(temp);
      out << result.report.dump(1) << "\n";
      if (!out) throw IoError(job.report.string(), "could not write");
    });
  }
  return result;
}

}  // namespace unshake
