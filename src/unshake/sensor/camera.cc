#include "unshake/sensor/camera.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "unshake/sensor/camera_limits.h"
#include "unshake/sensor/lens_profile.h"
#include "unshake/sensor/text_table.h"
#include "unshake/util/atomic_file.h"
#include "unshake/util/errors.h"

namespace unshake {

int64_t SecondsToNs(double seconds) { return std::llround(seconds * 1e9); }

Eigen::Matrix3d Camera::K() const {
  Eigen::Matrix3d k;
  k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return k;
}

Eigen::Vector3d Camera::PixelToRay(const Eigen::Vector2d& p) const {
  return lens.Undistort({(p.x() - cx) / fx, (p.y() - cy) / fy});
}

Eigen::Vector2d Camera::RayToPixel(const Eigen::Vector3d& ray) const {
  const Eigen::Vector2d d = lens.Distort(ray);
  return {fx * d.x() + cx, fy * d.y() + cy};
}

// A lens model fitted on a smaller field can fold back before the frame's corners: there the
// pixel has no ray and every trajectory through it would be NaN. The corners and edge middles
// bound the radius of every pixel.
static void RequireLensCoversFrame(const Camera& c) {
  const double w = c.width - 1.0, h = c.height - 1.0;
  for (const Eigen::Vector2d& p :
       {Eigen::Vector2d(0, 0), Eigen::Vector2d(w, 0), Eigen::Vector2d(0, h), Eigen::Vector2d(w, h),
        Eigen::Vector2d(w / 2, 0), Eigen::Vector2d(w / 2, h), Eigen::Vector2d(0, h / 2),
        Eigen::Vector2d(w, h / 2)}) {
    const Eigen::Vector2d back = c.RayToPixel(c.PixelToRay(p));
    Require(back.allFinite() && (back - p).norm() < 1e-6,
            "camera: the " + LensModelName(c.lens.model) + " lens model has no inverse at pixel (" +
                std::to_string(static_cast<int>(p.x())) + ", " +
                std::to_string(static_cast<int>(p.y())) +
                "): its coefficients do not fit a frame this size");
  }
}

void Camera::Validate() const {
  Require(width > 0 && height > 0, "camera: width and height must be positive");
  Require(std::isfinite(fx) && std::isfinite(fy) && fx > 0 && fy > 0,
          "camera: fx and fy must be positive (a camera JSON without them needs a photo whose "
          "EXIF has its 35 mm focal length)");
  Require(std::isfinite(cx) && std::isfinite(cy), "camera: cx and cy must be finite");
  Require(
      cam_from_imu.allFinite() &&
          (cam_from_imu * cam_from_imu.transpose() - Eigen::Matrix3d::Identity()).norm() < 1e-6 &&
          cam_from_imu.determinant() > 0,
      "camera: imu_to_camera must be a proper rotation (orthonormal, determinant +1)");
  Require(readout_ns >= 0, "camera: readout_s must not be negative");
  lens.Validate();
  RequireCameraInRange(*this);
  if (!lens.is_pinhole()) RequireLensCoversFrame(*this);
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

namespace {

// A camera JSON is ~300 bytes; a .gyroflow project holding its lens profile, a few MB.
constexpr std::uintmax_t kMaxCameraFileBytes = 64 << 20;

nlohmann::json ParseJsonFile(const std::filesystem::path& path) {
  RequireRegularFileOfAtMost(path, kMaxCameraFileBytes);
  std::ifstream in(path);
  if (!in) throw IoError(path.string(), "cannot open camera file");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw ParseError(path.string(), 0, std::string("not valid JSON: ") + e.what());
  }
}

// DESIGN.md's keys; "calibration" is the record `unshake calibrate` writes beside them.
const char* const kCameraKeys[] = {"width",
                                   "height",
                                   "fx",
                                   "fy",
                                   "cx",
                                   "cy",
                                   "imu_to_camera",
                                   "time_offset_s",
                                   "readout_s",
                                   "distortion_model",
                                   "distortion_coeffs",
                                   "calibration"};

// A misspelt key ("readout", "time_offset") would silently leave its default: refuse it, and
// point at the key it most likely meant (one that starts with it, or it with that one).
void RequireKnownKeys(const nlohmann::json& j, const std::string& file) {
  for (const auto& item : j.items()) {
    const std::string& key = item.key();
    const auto known = [&](const char* k) { return key == k; };
    if (std::any_of(std::begin(kCameraKeys), std::end(kCameraKeys), known)) continue;
    std::string hint;
    for (const char* k : kCameraKeys) {
      const std::string name = k;
      if (name.rfind(key, 0) == 0 || key.rfind(name, 0) == 0)
        hint = " (did you mean \"" + name + "\"?)";
    }
    std::string list;
    for (const char* k : kCameraKeys) list += std::string(list.empty() ? "" : ", ") + k;
    throw ParseError(file, 0, "unknown key \"" + key + "\"" + hint + "; a camera JSON has " + list);
  }
}

class JsonNumbers {
 public:
  JsonNumbers(const nlohmann::json& j, const std::string& file) : j_(j), file_(file) {}
  double Get(const char* key, bool required, double fallback) const {
    if (!j_.contains(key)) {
      if (required) throw ParseError(file_, 0, std::string("missing field \"") + key + "\"");
      return fallback;
    }
    if (!j_[key].is_number()) {
      throw ParseError(file_, 0, std::string("\"") + key + "\" must be a number");
    }
    const double v = j_[key].get<double>();
    if (!std::isfinite(v)) throw ParseError(file_, 0, std::string("\"") + key + "\" is not finite");
    return v;
  }

 private:
  const nlohmann::json& j_;
  const std::string& file_;
};

Eigen::Matrix3d ReadImuToCamera(const nlohmann::json& j, const std::string& file) {
  Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
  if (!j.contains("imu_to_camera")) return m;
  const auto& a = j["imu_to_camera"];
  bool ok = a.is_array() && a.size() == 3;
  for (int r = 0; ok && r < 3; ++r) {
    ok = a[r].is_array() && a[r].size() == 3;
    for (int col = 0; ok && col < 3; ++col) {
      ok = a[r][col].is_number();
      if (ok) m(r, col) = a[r][col].get<double>();
    }
  }
  if (!ok) throw ParseError(file, 0, "\"imu_to_camera\" must be a 3x3 array of numbers");
  return m;
}

LensDistortion ReadDistortion(const nlohmann::json& j, const std::string& file) {
  if (!j.contains("distortion_model")) {
    if (j.contains("distortion_coeffs")) {
      throw ParseError(file, 0,
                       "\"distortion_coeffs\" needs \"distortion_model\" (fisheye or "
                       "brown-conrady)");
    }
    return {};
  }
  if (!j["distortion_model"].is_string()) {
    throw ParseError(file, 0, "\"distortion_model\" must be a string");
  }
  LensModel model;
  try {
    model = ParseLensModel(j["distortion_model"].get<std::string>());
  } catch (const std::invalid_argument& e) {
    throw ParseError(file, 0, std::string("\"distortion_model\": ") + e.what());
  }
  const nlohmann::json none;
  return LensFromCoefficients(model,
                              j.contains("distortion_coeffs") ? j["distortion_coeffs"] : none, file,
                              "distortion_coeffs");
}

Camera CameraFromJson(const nlohmann::json& j, const std::string& file) {
  RequireKnownKeys(j, file);
  const JsonNumbers number(j, file);
  Camera c;
  const double width = number.Get("width", true, 0), height = number.Get("height", true, 0);
  RequireFieldInRange(file, "width", width, 1, kMaxCameraSidePx, "px");
  RequireFieldInRange(file, "height", height, 1, kMaxCameraSidePx, "px");
  if (width != std::floor(width) || height != std::floor(height)) {
    throw ParseError(file, 0, "\"width\" and \"height\" must be positive integers");
  }
  c.width = static_cast<int>(width);
  c.height = static_cast<int>(height);
  // Without fx the focal length is left unknown (0): a photo's EXIF may give it (photo).
  c.fx = number.Get("fx", false, 0);
  c.fy = number.Get("fy", false, c.fx);
  const bool no_focal = !j.contains("fx") && !j.contains("fy");
  if (!no_focal && (c.fx <= 0 || c.fy <= 0))
    throw ParseError(file, 0, "\"fx\" and \"fy\" must be positive");
  c.cx = number.Get("cx", false, (c.width - 1) / 2.0);
  c.cy = number.Get("cy", false, (c.height - 1) / 2.0);
  const double time_offset_s = number.Get("time_offset_s", false, 0);
  RequireFieldInRange(file, "time_offset_s", time_offset_s, -kMaxTimeOffsetS, kMaxTimeOffsetS, "s");
  c.time_offset_ns = SecondsToNs(time_offset_s);
  const double readout_s = number.Get("readout_s", false, 0);
  if (readout_s < 0) throw ParseError(file, 0, "\"readout_s\" must not be negative");
  RequireFieldInRange(file, "readout_s", readout_s, 0, kMaxReadoutS, "s");
  c.readout_ns = SecondsToNs(readout_s);
  c.cam_from_imu = ReadImuToCamera(j, file);
  c.lens = ReadDistortion(j, file);
  return c;
}

}  // namespace

Camera ReadCameraJson(const std::filesystem::path& path) {
  const nlohmann::json j = ParseJsonFile(path);
  const std::string file = path.string();
  if (!j.is_object()) throw ParseError(file, 0, "a camera file must hold a JSON object");
  Camera c =
      IsGyroflowLensProfile(j) ? CameraFromGyroflowProfile(j, file) : CameraFromJson(j, file);
  try {
    if (c.fx == 0 && c.fy == 0) {  // focal length unknown: the rest must still hold
      Camera with_focal = c;
      with_focal.fx = with_focal.fy = std::max(c.width, c.height);
      with_focal.Validate();
    } else {
      c.Validate();
    }
  } catch (const std::invalid_argument& e) {
    throw ParseError(file, 0, e.what());
  }
  return c;
}

double FocalPxFrom35mm(double focal_35mm, int width, int height) {
  Require(std::isfinite(focal_35mm) && focal_35mm > 1 && focal_35mm < 5000,
          "a 35 mm equivalent focal length must be in (1, 5000) mm");
  // The 35 mm equivalent matches the diagonal field of view of a 36 × 24 mm frame.
  return focal_35mm * std::hypot(width, height) / std::hypot(36.0, 24.0);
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
  if (!c.lens.is_pinhole()) {
    j["distortion_model"] = LensModelName(c.lens.model);
    j["distortion_coeffs"] = nlohmann::json::array();
    for (int i = 0; i < LensCoefficientCount(c.lens.model); ++i) {
      j["distortion_coeffs"].push_back(c.lens.coeffs[i]);
    }
  }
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
