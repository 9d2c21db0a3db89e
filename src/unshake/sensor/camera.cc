#include "unshake/sensor/camera.h"

#include <Eigen/Dense>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "unshake/util/atomic_file.h"
#include "unshake/util/errors.h"

namespace unshake {

int64_t SecondsToNs(double seconds) { return std::llround(seconds * 1e9); }

Eigen::Matrix3d Camera::K() const {
  Eigen::Matrix3d k;
  k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return k;
}

void Camera::Validate() const {
  Require(width > 0 && height > 0, "camera: width and height must be positive");
  Require(std::isfinite(fx) && std::isfinite(fy) && fx > 0 && fy > 0,
          "camera: fx and fy must be positive");
  Require(std::isfinite(cx) && std::isfinite(cy), "camera: cx and cy must be finite");
  Require(cam_from_imu.allFinite() &&
              (cam_from_imu * cam_from_imu.transpose() - Eigen::Matrix3d::Identity()).norm() <
                  1e-6 &&
              cam_from_imu.determinant() > 0,
          "camera: imu_to_camera must be a proper rotation (orthonormal, determinant +1)");
  Require(readout_ns >= 0, "camera: readout_s must not be negative");
}

Camera Camera::Scaled(double s) const {
  Camera c = *this;
  c.width = static_cast<int>(std::lround(width * s));
  c.height = static_cast<int>(std::lround(height * s));
  c.fx *= s;
  c.fy *= s;
  c.cx = (cx + 0.5) * s - 0.5;
  c.cy = (cy + 0.5) * s - 0.5;
  return c;
}

Camera ReadCameraJson(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw IoError(path.string(), "cannot open camera file");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw ParseError(path.string(), 0, std::string("not valid JSON: ") + e.what());
  }
  const std::string file = path.string();
  auto number = [&](const char* key, bool required, double fallback) -> double {
    if (!j.contains(key)) {
      if (required) throw ParseError(file, 0, std::string("missing field \"") + key + "\"");
      return fallback;
    }
    if (!j[key].is_number()) throw ParseError(file, 0, std::string("\"") + key + "\" must be a number");
    const double v = j[key].get<double>();
    if (!std::isfinite(v)) throw ParseError(file, 0, std::string("\"") + key + "\" is not finite");
    return v;
  };
  Camera c;
  const double width = number("width", true, 0), height = number("height", true, 0);
  if (width < 1 || height < 1 || width != std::floor(width) || height != std::floor(height)) {
    throw ParseError(file, 0, "\"width\" and \"height\" must be positive integers");
  }
  c.width = static_cast<int>(width);
  c.height = static_cast<int>(height);
  c.fx = number("fx", true, 0);
  c.fy = number("fy", false, c.fx);
  if (c.fx <= 0 || c.fy <= 0) throw ParseError(file, 0, "\"fx\" and \"fy\" must be positive");
  c.cx = number("cx", false, (c.width - 1) / 2.0);
  c.cy = number("cy", false, (c.height - 1) / 2.0);
  c.time_offset_ns = SecondsToNs(number("time_offset_s", false, 0));
  const double readout_s = number("readout_s", false, 0);
  if (readout_s < 0) throw ParseError(file, 0, "\"readout_s\" must not be negative");
  c.readout_ns = SecondsToNs(readout_s);
  if (j.contains("imu_to_camera")) {
    const auto& m = j["imu_to_camera"];
    bool ok = m.is_array() && m.size() == 3;
    for (int r = 0; ok && r < 3; ++r) {
      ok = m[r].is_array() && m[r].size() == 3;
      for (int col = 0; ok && col < 3; ++col) {
        ok = m[r][col].is_number();
        if (ok) c.cam_from_imu(r, col) = m[r][col].get<double>();
      }
    }
    if (!ok) throw ParseError(file, 0, "\"imu_to_camera\" must be a 3x3 array of numbers");
  }
  try {
    c.Validate();
  } catch (const std::invalid_argument& e) {
    throw ParseError(file, 0, e.what());
  }
  return c;
}

nlohmann::json CameraToJson(const Camera& c) {
  nlohmann::json j = {{"width", c.width},
                      {"height", c.height},
                      {"fx", c.fx},
                      {"fy", c.fy},
                      {"cx", c.cx},
                      {"cy", c.cy},
                      {"time_offset_s", c.time_offset_ns * 1e-9},
                      {"readout_s", c.readout_ns * 1e-9}};
  j["imu_to_camera"] = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) {
    j["imu_to_camera"].push_back(
        {c.cam_from_imu(r, 0), c.cam_from_imu(r, 1), c.cam_from_imu(r, 2)});
  }
  return j;
}

void WriteCameraJson(const std::filesystem::path& path, const Camera& c) {
  const nlohmann::json j = CameraToJson(c);
  WriteAtomically(path, [&](const std::filesystem::path& temp) {
    std::ofstream out(temp);
    out << j.dump(1) << "\n";
    if (!out) throw IoError(path.string(), "could not write");
  });
}

int64_t Exposure::RowStartNs(double y, int height) const {
  const double frac = height > 1 ? y / (height - 1) : 0.0;
  return start_ns + std::llround(frac * static_cast<double>(readout_ns));
}

void Exposure::Validate() const {
  Require(duration_ns > 0, "exposure: duration must be positive");
  Require(readout_ns >= 0, "exposure: readout must not be negative");
}

}  // namespace unshake
