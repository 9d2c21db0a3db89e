#include "unshake/motion/translation.h"

#include <algorithm>

#include "unshake/util/errors.h"

namespace unshake {

CameraTranslation CameraTranslation::AboutPivot(const Eigen::Vector3d& pivot_cam_m) {
  Require(pivot_cam_m.allFinite(), "rotation centre must be finite");
  CameraTranslation t;
  t.kind_ = Kind::kPivot;
  t.pivot_cam_m_ = pivot_cam_m;
  return t;
}

CameraTranslation CameraTranslation::FromSamples(std::vector<int64_t> t_ns,
                                                 std::vector<Eigen::Vector3d> position_world_m,
                                                 std::vector<Eigen::Vector3d> velocity_world_m_s) {
  Require(!t_ns.empty() && t_ns.size() == position_world_m.size() &&
              t_ns.size() == velocity_world_m_s.size(),
          "camera translation needs one position and one velocity per time");
  for (std::size_t i = 0; i < t_ns.size(); ++i) {
    Require(i == 0 || t_ns[i] > t_ns[i - 1], "camera translation times must increase");
    Require(position_world_m[i].allFinite() && velocity_world_m_s[i].allFinite(),
            "camera translation samples must be finite");
  }
  CameraTranslation t;
  t.kind_ = Kind::kSamples;
  t.t_ns_ = std::move(t_ns);
  t.position_ = std::move(position_world_m);
  t.velocity_ = std::move(velocity_world_m_s);
  return t;
}

Eigen::Vector3d CameraTranslation::PositionWorld(int64_t t) const {
  Require(kind_ == Kind::kSamples, "camera translation: positions need samples");
  if (t <= t_ns_.front())
    return position_.front() + velocity_.front() * ((t - t_ns_.front()) * 1e-9);
  if (t >= t_ns_.back()) return position_.back() + velocity_.back() * ((t - t_ns_.back()) * 1e-9);
  const std::size_t i = std::upper_bound(t_ns_.begin(), t_ns_.end(), t) - t_ns_.begin() - 1;
  const double h = (t_ns_[i + 1] - t_ns_[i]) * 1e-9;
  const double s = static_cast<double>(t - t_ns_[i]) / (t_ns_[i + 1] - t_ns_[i]);
  const double s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * position_[i] + (s3 - 2 * s2 + s) * h * velocity_[i] +
         (-2 * s3 + 3 * s2) * position_[i + 1] + (s3 - s2) * h * velocity_[i + 1];
}

}  // namespace unshake
