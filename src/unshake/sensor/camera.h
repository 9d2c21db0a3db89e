// The camera model and the exposure timing (DESIGN.md, "Files").
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json_fwd.hpp>

namespace unshake {

struct Camera {
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  Eigen::Matrix3d cam_from_imu = Eigen::Matrix3d::Identity();
  int64_t time_offset_ns = 0;  // camera_time = imu_time + time_offset
  int64_t readout_ns = 0;      // rolling shutter: first row to last row

  Eigen::Matrix3d K() const;
  // Throws std::invalid_argument if sizes or focal lengths are not positive or cam_from_imu is
  // not a proper rotation.
  void Validate() const;
  // The same camera for an image scaled by `s` (pixel centres stay at integers).
  Camera Scaled(double s) const;
};

// Reads DESIGN.md's camera JSON; throws IoError / ParseError naming the file and field.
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
int64_t SecondsToNs(double seconds);

}  // namespace unshake
