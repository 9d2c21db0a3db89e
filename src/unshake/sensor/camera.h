// The camera model and the exposure timing (DESIGN.md, "Files").
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json_fwd.hpp>

#include "unshake/sensor/lens.h"

namespace unshake {

struct Camera {
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  Eigen::Matrix3d cam_from_imu = Eigen::Matrix3d::Identity();
  int64_t time_offset_ns = 0;  // camera_time = imu_time + time_offset
  int64_t readout_ns = 0;      // rolling shutter: first row to last row
  LensDistortion lens;         // pinhole unless the camera file gives a distortion model

  Eigen::Matrix3d K() const;
  // The ray pixel `p` sees, in camera axes and of positive scale: K⁻¹, then the lens's
  // undistortion. NaN where the lens model cannot be inverted.
  Eigen::Vector3d PixelToRay(const Eigen::Vector2d& p) const;
  // Where a ray lands, in pixels: the lens's distortion, then K.
  Eigen::Vector2d RayToPixel(const Eigen::Vector3d& ray) const;
  // Throws std::invalid_argument if sizes or focal lengths are not positive, cam_from_imu is
  // not a proper rotation, or the lens model folds back inside the frame.
  void Validate() const;
  // The same camera for an image scaled by `s` (pixel centres stay at integers).
  Camera Scaled(double s) const;
};

// Reads a camera file: DESIGN.md's camera JSON (an unknown key is an error that names it) or a
// Gyroflow lens profile (docs/formats.md), told apart by their keys. Throws IoError /
// ParseError naming the file and the field. A camera JSON without fx/fy leaves them 0
// (unknown), for a photo's EXIF to give (FocalPxFrom35mm); Validate() refuses it otherwise.
Camera ReadCameraJson(const std::filesystem::path& path);
void WriteCameraJson(const std::filesystem::path& path, const Camera& camera);
// The camera JSON object WriteCameraJson writes (for files that add fields to it).
nlohmann::json CameraToJson(const Camera& camera);

// One frame's exposure, on the camera clock. Row y is exposed over
// [start + y/(H-1) * readout, that + duration].
struct Exposure {
  int64_t start_ns = 0;
  int64_t duration_ns = 0;
  int64_t readout_ns = 0;

  // Middle row, middle of its exposure: the time of the latent (sharp) image.
  int64_t reference_ns() const { return start_ns + readout_ns / 2 + duration_ns / 2; }
  int64_t RowStartNs(double y, int height) const;
  int64_t end_ns() const { return start_ns + readout_ns + duration_ns; }
  void Validate() const;
};

// Seconds (as in files and on the command line) to nanoseconds, rounded.
// fx in px of a width × height frame from a 35 mm equivalent focal length (EXIF
// FocalLengthIn35mmFilm): the same diagonal field of view as on a 36 × 24 mm frame.
double FocalPxFrom35mm(double focal_35mm, int width, int height);

int64_t SecondsToNs(double seconds);

}  // namespace unshake
