#include "unshake/sensor/lens_profile.h"

#include <array>
#include <cmath>
#include <nlohmann/json.hpp>

#include "unshake/util/errors.h"

namespace unshake {

namespace {

// The profile itself, or a .gyroflow project's copy of it.
const nlohmann::json& ProfileOf(const nlohmann::json& j) {
  if (j.contains("calibration_data") && j["calibration_data"].is_object()) {
    return j["calibration_data"];
  }
  return j;
}

bool HasProfileKeys(const nlohmann::json& j) {
  return j.is_object() && (j.contains("calib_dimension") || j.contains("fisheye_params"));
}

std::array<int, 2> ReadCalibDimension(const nlohmann::json& p, const std::string& file) {
  if (!p.contains("calib_dimension")) {
    throw ParseError(file, 0, "lens profile: missing field \"calib_dimension\"");
  }
  const nlohmann::json& d = p["calib_dimension"];
  auto side = [&](const char* key) {
    if (!d.is_object() || !d.contains(key) || !d[key].is_number()) {
      throw ParseError(
          file, 0, std::string("lens profile: \"calib_dimension\" needs a number \"") + key + "\"");
    }
    const double v = d[key].get<double>();
    if (!(v >= 1 && v <= 1e5 && v == std::floor(v))) {
      throw ParseError(file, 0,
                       std::string("lens profile: \"calib_dimension.") + key +
                           "\" must be a positive whole number of pixels");
    }
    return static_cast<int>(v);
  };
  return {side("w"), side("h")};
}

LensModel ReadProfileModel(const nlohmann::json& p, const std::string& file) {
  // Gyroflow's default (null or absent) is OpenCV's fisheye; old profiles flag the standard
  // model with "use_opencv_standard".
  if (p.contains("distortion_model") && p["distortion_model"].is_string()) {
    const std::string name = p["distortion_model"].get<std::string>();
    if (name == "opencv_fisheye") return LensModel::kFisheye;
    if (name == "opencv_standard") return LensModel::kBrownConrady;
    throw ParseError(file, 0,
                     "lens profile: distortion_model \"" + name +
                         "\" is not supported (unshake reads opencv_fisheye and "
                         "opencv_standard)");
  }
  if (p.value("use_opencv_standard", false) && !p.value("use_opencv_fisheye", false)) {
    return LensModel::kBrownConrady;
  }
  return LensModel::kFisheye;
}

// Where the camera matrix and coefficients are: "fisheye_params" (every current profile, for
// every model), or "calib_params" in old standard-model profiles.
const nlohmann::json& ReadParams(const nlohmann::json& p, const std::string& file,
                                 std::string* key) {
  for (const char* k : {"fisheye_params", "calib_params"}) {
    if (p.contains(k) && p[k].is_object() && p[k].contains("camera_matrix")) {
      *key = k;
      return p[k];
    }
  }
  throw ParseError(file, 0, "lens profile: missing field \"fisheye_params.camera_matrix\"");
}

void ReadCameraMatrix(const nlohmann::json& params, const std::string& file, const std::string& key,
                      Camera* c) {
  const nlohmann::json& m = params["camera_matrix"];
  double k[3][3];
  bool ok = m.is_array() && m.size() == 3;
  for (int r = 0; ok && r < 3; ++r) {
    ok = m[r].is_array() && m[r].size() == 3;
    for (int col = 0; ok && col < 3; ++col) {
      ok = m[r][col].is_number() && std::isfinite(m[r][col].get<double>());
      if (ok) k[r][col] = m[r][col].get<double>();
    }
  }
  const std::string field = "\"" + key + ".camera_matrix\"";
  if (!ok) throw ParseError(file, 0, "lens profile: " + field + " must be a 3x3 array of numbers");
  if (k[0][1] != 0 || k[1][0] != 0 || k[2][0] != 0 || k[2][1] != 0 || k[2][2] != 1) {
    throw ParseError(file, 0,
                     "lens profile: " + field + " must be [[fx,0,cx],[0,fy,cy],[0,0,1]] (no skew)");
  }
  c->fx = k[0][0];
  c->fy = k[1][1];
  c->cx = k[0][2];
  c->cy = k[1][2];
}

// Anamorphic stretches and digital lenses (GoPro SuperView, ...) remap the frame after the lens:
// a kernel through the lens model alone would be wrong, so they are refused, not dropped.
void RequireNoRemap(const nlohmann::json& p, const std::string& file) {
  for (const char* key : {"input_horizontal_stretch", "input_vertical_stretch"}) {
    if (p.contains(key) && p[key].is_number() && p[key].get<double>() != 1.0) {
      throw ParseError(file, 0,
                       std::string("lens profile: \"") + key + "\" " + p[key].dump() +
                           " (an anamorphic stretch) is not supported");
    }
  }
  if (p.contains("digital_lens") && p["digital_lens"].is_string() &&
      !p["digital_lens"].get<std::string>().empty()) {
    throw ParseError(file, 0,
                     "lens profile: digital_lens \"" + p["digital_lens"].get<std::string>() +
                         "\" is not supported");
  }
}

int64_t ReadReadoutNs(const nlohmann::json& p, const std::string& file) {
  if (!p.contains("frame_readout_time") || p["frame_readout_time"].is_null()) return 0;
  const nlohmann::json& r = p["frame_readout_time"];
  const double ms = r.is_number() ? r.get<double>() : -1;
  if (!(ms >= 0 && ms <= 1000)) {
    throw ParseError(
        file, 0, "lens profile: \"frame_readout_time\" must be in [0, 1000] ms, not " + r.dump());
  }
  return SecondsToNs(ms * 1e-3);
}

}  // namespace

bool IsGyroflowLensProfile(const nlohmann::json& j) { return HasProfileKeys(ProfileOf(j)); }

LensDistortion LensFromCoefficients(LensModel model, const nlohmann::json& coeffs,
                                    const std::string& file, const std::string& key) {
  LensDistortion lens;
  lens.model = model;
  if (model == LensModel::kPinhole) {
    if (!coeffs.is_null() && !(coeffs.is_array() && coeffs.empty())) {
      throw ParseError(file, 0, "\"" + key + "\" given for a pinhole camera");
    }
    return lens;
  }
  const std::size_t needed = model == LensModel::kFisheye ? 4 : 5;
  const bool short_ok = model == LensModel::kBrownConrady && coeffs.size() == 4;  // k3 = 0
  if (!coeffs.is_array() || (coeffs.size() < needed && !short_ok)) {
    throw ParseError(file, 0,
                     "\"" + key + "\" must be an array of " + std::to_string(needed) +
                         " numbers for the " + LensModelName(model) + " model (" +
                         (model == LensModel::kFisheye ? "k1, k2, k3, k4" : "k1, k2, p1, p2, k3") +
                         ")");
  }
  for (std::size_t i = 0; i < coeffs.size(); ++i) {
    if (!coeffs[i].is_number() || !std::isfinite(coeffs[i].get<double>())) {
      throw ParseError(file, 0,
                       "\"" + key + "\"[" + std::to_string(i) + "] must be a finite number");
    }
    const double v = coeffs[i].get<double>();
    if (i < needed) {
      lens.coeffs[i] = v;
    } else if (v != 0) {
      // OpenCV's rational and thin-prism terms (k4..k6, s1..s4, τ) are not modelled.
      throw ParseError(file, 0,
                       "\"" + key + "\"[" + std::to_string(i) + "] = " + coeffs[i].dump() +
                           ": only the first " + std::to_string(needed) + " coefficients of the " +
                           LensModelName(model) + " model are supported");
    }
  }
  return lens;
}

Camera CameraFromGyroflowProfile(const nlohmann::json& j, const std::string& file) {
  const nlohmann::json& p = ProfileOf(j);
  Camera c;
  const std::array<int, 2> size = ReadCalibDimension(p, file);
  c.width = size[0];
  c.height = size[1];
  RequireNoRemap(p, file);
  std::string key;
  const nlohmann::json& params = ReadParams(p, file, &key);
  ReadCameraMatrix(params, file, key, &c);
  const nlohmann::json none;
  c.lens = LensFromCoefficients(
      ReadProfileModel(p, file),
      params.contains("distortion_coeffs") ? params["distortion_coeffs"] : none, file,
      key + ".distortion_coeffs");
  c.readout_ns = ReadReadoutNs(p, file);
  return c;
}

}  // namespace unshake
