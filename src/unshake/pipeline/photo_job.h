// One photo job from files to files, as `unshake photo` runs it: read the photo, the log and the
// camera, deblur (DeblurPhoto), write the photo atomically with the input's metadata, then the
// report. What batch runs (pipeline/batch.h) and what the library example does.
#pragma once

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace unshake {

struct PhotoJob {
  std::filesystem::path input, output, imu, camera;
  std::filesystem::path report;  // empty: none
  std::string imu_format = "auto";
  double exposure_start_s = NAN;
  double exposure_s = NAN;     // NaN: the photo's EXIF ExposureTime
  double readout_s = NAN;      // NaN: the camera's
  double time_offset_s = NAN;  // NaN: the camera's
  std::string method = "auto", forward_model = "auto";
  double noise = -1;  // < 0: estimated
  bool linear = false, refine = false, no_guard = false;
  std::vector<double> gyro_bias_rad_s;  // empty, or BX, BY, BZ in IMU axes (subtracted)
  std::string calibrate;  // empty: no online calibration; else its targets ("default": bare flag)

  // Throws std::invalid_argument / IoError for what the job cannot run with: a missing input,
  // an output equal to an input or in a missing folder, bad numbers.
  void Validate() const;
  // The files the job writes (output, and the report when asked).
  std::vector<std::filesystem::path> Outputs() const;
  // Every output exists (each is written atomically, so existing means complete).
  bool Complete() const;
};

struct PhotoJobResult {
  nlohmann::json report;  // as `photo --report` writes it
  std::vector<std::string> warnings;
};

// Runs the job; throws (IoError, ParseError, std::invalid_argument) and writes nothing when it
// cannot.
PhotoJobResult RunPhotoJob(const PhotoJob& job);

}  // namespace unshake
