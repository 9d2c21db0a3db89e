#include "unshake/video/flow_translation.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "unshake/util/errors.h"

namespace unshake {

void FlowTranslationOptions::Validate() const {
  Require(flow_downscale >= 1 && flow_downscale <= 8, "flow: downscale must be in [1, 8]");
  Require(max_round_trip_px > 0 && max_round_trip_px < 100,
          "flow: round trip must be in (0, 100) px");
  Require(min_gradient >= 0 && min_gradient < 255, "flow: gradient threshold must be in [0, 255)");
  Require(min_trusted_fraction >= 0 && min_trusted_fraction <= 1,
          "flow: trusted fraction must be in [0, 1]");
  Require(min_exposure_shift_px >= 0 && min_exposure_shift_px < 100,
          "flow: minimum shift must be in [0, 100) px");
}

double TranslationField::MaxSpeedPxS() const {
  double speed = 0;
  for (const auto& v : velocity_px_s) speed = std::max(speed, v.norm());
  return speed;
}

namespace {

// Vectors whose round trip a -> b -> a returns within `max_px` (flow scale), where a has texture.
cv::Mat TrustedVectors(const cv::Mat& there, const cv::Mat& back, const cv::Mat& texture,
                       double max_px) {
  cv::Mat map(there.size(), CV_32FC2);
  for (int y = 0; y < there.rows; ++y) {
    const cv::Vec2f* f = there.ptr<cv::Vec2f>(y);
    cv::Vec2f* m = map.ptr<cv::Vec2f>(y);
    for (int x = 0; x < there.cols; ++x) m[x] = cv::Vec2f(x + f[x][0], y + f[x][1]);
  }
  cv::Mat back_there;
  cv::remap(back, back_there, map, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
            cv::Scalar(1e6, 1e6));
  cv::Mat trusted(there.size(), CV_8U);
  const float max2 = static_cast<float>(max_px * max_px);
  for (int y = 0; y < there.rows; ++y) {
    const cv::Vec2f* f = there.ptr<cv::Vec2f>(y);
    const cv::Vec2f* b = back_there.ptr<cv::Vec2f>(y);
    const uchar* t = texture.ptr<uchar>(y);
    uchar* out = trusted.ptr<uchar>(y);
    for (int x = 0; x < there.cols; ++x) {
      const cv::Vec2f e = f[x] + b[x];
      out[x] = (t[x] && e.dot(e) <= max2) ? 255 : 0;
    }
  }
  return trusted;
}

cv::Mat Textured(const cv::Mat& grey, double min_gradient) {
  cv::Mat gx, gy, magnitude;
  cv::Sobel(grey, gx, CV_32F, 1, 0, 3, 0.25);
  cv::Sobel(grey, gy, CV_32F, 0, 1, 3, 0.25);
  cv::magnitude(gx, gy, magnitude);
  cv::blur(magnitude, magnitude, cv::Size(5, 5));
  return magnitude >= min_gradient;
}

double Median(std::vector<double>& v) {
  if (v.empty()) return 0;
  auto mid = v.begin() + v.size() / 2;
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace

PairFlow ComputePairFlow(const cv::Mat& grey_a, const cv::Mat& grey_b,
                         const FlowTranslationOptions& options) {
  options.Validate();
  Require(grey_a.type() == CV_8UC1 && grey_b.type() == CV_8UC1 && grey_a.size() == grey_b.size(),
          "flow needs two CV_8UC1 frames of one size");
  PairFlow pair;
  pair.downscale = options.flow_downscale;
  cv::Mat a = grey_a, b = grey_b;
  if (pair.downscale > 1) {
    const cv::Size small(std::max(1, grey_a.cols / pair.downscale),
                         std::max(1, grey_a.rows / pair.downscale));
    cv::resize(grey_a, a, small, 0, 0, cv::INTER_AREA);
    cv::resize(grey_b, b, small, 0, 0, cv::INTER_AREA);
  }
  cv::Ptr<cv::DISOpticalFlow> dis = cv::DISOpticalFlow::create(cv::DISOpticalFlow::PRESET_MEDIUM);
  dis->calc(a, b, pair.forward);
  dis->calc(b, a, pair.backward);
  const double max_px = options.max_round_trip_px / pair.downscale;
  pair.trusted_a =
      TrustedVectors(pair.forward, pair.backward, Textured(a, options.min_gradient), max_px);
  pair.trusted_b =
      TrustedVectors(pair.backward, pair.forward, Textured(b, options.min_gradient), max_px);
  return pair;
}

TranslationField ResidualVelocity(const cv::Mat& to_neighbour, const cv::Mat& trusted,
                                  int downscale, const CameraMotion& motion, const Camera& camera,
                                  const Exposure& self, const Exposure& neighbour, int tiles_x,
                                  int tiles_y) {
  Require(tiles_x >= 1 && tiles_y >= 1, "flow: the tile grid must be at least 1x1");
  const Eigen::Matrix3d K = camera.K(), K_inv = K.inverse();
  const int h = camera.height;
  // A row's blurred image sits at the middle of its exposure (the kernel's centroid, for a
  // steady motion): the flow between blurred frames is the motion between those times.
  auto row_time = [h](const Exposure& e, double y) {
    return e.RowStartNs(y, h) + e.duration_ns / 2;
  };
  std::vector<Eigen::Matrix3d> neighbour_px_from_world(h);
  for (int y = 0; y < h; ++y) {
    neighbour_px_from_world[y] =
        K * motion.WorldFromCam(row_time(neighbour, y)).toRotationMatrix().transpose();
  }
  // Through a distorting lens the rotation's flow goes pixel → ray → turned ray → pixel; the
  // pinhole keeps its plain matrix product.
  const bool lens = !camera.lens.is_pinhole();
  auto rotated_pixel = [&](const Eigen::Matrix3d& world_from_cam, double x, double y, int y_there,
                           Eigen::Vector2d* q_px) {
    const Eigen::Vector3d ray =
        neighbour_px_from_world[y_there] * (world_from_cam * camera.PixelToRay({x, y}));
    if (!(ray.z() > 0)) return false;
    *q_px = camera.RayToPixel(K_inv * ray);
    return q_px->allFinite();
  };
  TranslationField field;
  field.tiles_x = tiles_x;
  field.tiles_y = tiles_y;
  std::vector<std::vector<double>> vx(tiles_x * tiles_y), vy(tiles_x * tiles_y);
  std::vector<int> covered(tiles_x * tiles_y, 0);
  std::vector<double> all_x, all_y;
  const double s = downscale, centre = (downscale - 1) / 2.0;
  for (int v = 0; v < to_neighbour.rows; ++v) {
    const double y = v * s + centre;
    const int64_t t_self = row_time(self, y);
    const Eigen::Matrix3d world_from_cam = motion.WorldFromCam(t_self).toRotationMatrix();
    const Eigen::Matrix3d world_from_px = world_from_cam * K_inv;
    const cv::Vec2f* f = to_neighbour.ptr<cv::Vec2f>(v);
    const uchar* ok = trusted.ptr<uchar>(v);
    const int ty = std::min(tiles_y - 1, static_cast<int>(y * tiles_y / h));
    for (int u = 0; u < to_neighbour.cols; ++u) {
      const double x = u * s + centre;
      const int tx = std::min(tiles_x - 1, static_cast<int>(x * tiles_x / camera.width));
      ++covered[ty * tiles_x + tx];
      if (!ok[u]) continue;
      const Eigen::Vector2d measured(f[u][0] * s, f[u][1] * s);
      const int y_there = std::clamp(static_cast<int>(std::lround(y + measured.y())), 0, h - 1);
      Eigen::Vector2d q_px;
      if (lens) {
        if (!rotated_pixel(world_from_cam, x, y, y_there, &q_px)) continue;
      } else {
        const Eigen::Vector3d q =
            neighbour_px_from_world[y_there] * (world_from_px * Eigen::Vector3d(x, y, 1));
        if (q.z() <= 0) continue;
        q_px = q.head<2>() / q.z();
      }
      const Eigen::Vector2d rotation_flow = q_px - Eigen::Vector2d(x, y);
      const double dt_s = (row_time(neighbour, y_there) - t_self) * 1e-9;
      if (std::fabs(dt_s) < 1e-6) continue;
      const Eigen::Vector2d velocity = (measured - rotation_flow) / dt_s;
      vx[ty * tiles_x + tx].push_back(velocity.x());
      vy[ty * tiles_x + tx].push_back(velocity.y());
      all_x.push_back(velocity.x());
      all_y.push_back(velocity.y());
    }
  }
  for (int i = 0; i < tiles_x * tiles_y; ++i) {
    field.trusted_fraction.push_back(covered[i] ? static_cast<double>(vx[i].size()) / covered[i]
                                                : 0.0);
    field.velocity_px_s.emplace_back(Median(vx[i]), Median(vy[i]));
  }
  field.median_px_s = Eigen::Vector2d(Median(all_x), Median(all_y));
  return field;
}

TranslationField CombineVelocities(const std::vector<TranslationField>& fields, int64_t exposure_ns,
                                   const FlowTranslationOptions& options) {
  Require(!fields.empty(), "flow: no velocity fields to combine");
  TranslationField out;
  out.tiles_x = fields[0].tiles_x;
  out.tiles_y = fields[0].tiles_y;
  const int n = out.tiles_x * out.tiles_y;
  Eigen::Vector2d median = Eigen::Vector2d::Zero();
  for (const auto& f : fields) {
    Require(f.tiles_x == out.tiles_x && f.tiles_y == out.tiles_y,
            "flow: fields of different grids");
    median += f.median_px_s / static_cast<double>(fields.size());
  }
  out.median_px_s = median;
  const double exposure_s = exposure_ns * 1e-9;
  for (int i = 0; i < n; ++i) {
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    double weight = 0;
    for (const auto& f : fields) {
      if (f.trusted_fraction[i] < options.min_trusted_fraction) continue;
      sum += f.trusted_fraction[i] * f.velocity_px_s[i];
      weight += f.trusted_fraction[i];
    }
    Eigen::Vector2d v = weight > 0 ? Eigen::Vector2d(sum / weight) : median;
    if (v.norm() * exposure_s < options.min_exposure_shift_px) v.setZero();
    out.velocity_px_s.push_back(v);
    out.trusted_fraction.push_back(weight / fields.size());
  }
  return out;
}

}  // namespace unshake
