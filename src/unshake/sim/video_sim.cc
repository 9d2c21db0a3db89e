#include "unshake/sim/video_sim.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "unshake/util/errors.h"

namespace unshake {

void WalkingClipOptions::Validate() const {
  Require(frames >= 1 && frames <= 10000, "walking clip: frames must be in [1, 10000]");
  Require(frame_rate_hz > 0 && frame_rate_hz <= 1000,
          "walking clip: frame rate must be in (0, 1000] Hz");
  Require(exposure_s > 0 && exposure_s <= 1 / frame_rate_hz,
          "walking clip: exposure must be positive and at most the frame interval");
  Require(velocity_m_s.allFinite() && velocity_m_s.norm() < 100,
          "walking clip: velocity must be finite, < 100 m/s");
  Require(std::isfinite(bob_amplitude_m) && std::fabs(bob_amplitude_m) < 1,
          "walking clip: bob must be < 1 m");
  Require(plane_depth_m > 0.1 && plane_depth_m < 1e4,
          "walking clip: plane depth must be in (0.1, 1e4) m");
  Require(noise_sigma >= 0 && noise_sigma < 0.5, "walking clip: noise sigma must be in [0, 0.5)");
  Require(max_step_px > 0 && max_step_px <= 1,
          "walking clip: sub-sample step must be in (0, 1] px");
}

Eigen::Vector3d WalkingPosition(const WalkingClipOptions& o, int64_t t_ns) {
  const double t = t_ns * 1e-9 - o.first_exposure_start_s;
  Eigen::Vector3d c = o.velocity_m_s * t;
  c.y() += o.bob_amplitude_m * std::sin(2 * M_PI * o.bob_frequency_hz * t);
  return c;
}

namespace {

// Reflect-101 index into [0, n): the plane is tiled by mirrored copies of the texture.
int Mirror(int i, int n) {
  if (n == 1) return 0;
  const int period = 2 * n - 2;
  i %= period;
  if (i < 0) i += period;
  return i < n ? i : period - i;
}

// Adds the plane's colour seen by each pixel of row `y` at time t to `acc` (width x channels).
void AccumulateRowView(const cv::Mat& texture, const Camera& camera,
                       const Eigen::Matrix3d& world_from_cam, const Eigen::Vector3d& centre_m,
                       double depth_m, int y, double* acc) {
  const int ch = texture.channels();
  const Eigen::Matrix3d K_inv = camera.K().inverse();
  for (int x = 0; x < camera.width; ++x) {
    const Eigen::Vector3d d = world_from_cam * (K_inv * Eigen::Vector3d(x, y, 1.0));
    const double s = (depth_m - centre_m.z()) / d.z();
    const Eigen::Vector3d X = centre_m + s * d;
    // One texel per pixel at the plane's depth, texture origin at the first frame's centre.
    const double u = camera.fx * X.x() / depth_m + camera.cx;
    const double v = camera.fy * X.y() / depth_m + camera.cy;
    const int u0 = static_cast<int>(std::floor(u)), v0 = static_cast<int>(std::floor(v));
    const double au = u - u0, av = v - v0;
    const int xa = Mirror(u0, texture.cols), xb = Mirror(u0 + 1, texture.cols);
    const float* ra = texture.ptr<float>(Mirror(v0, texture.rows));
    const float* rb = texture.ptr<float>(Mirror(v0 + 1, texture.rows));
    double* a = acc + static_cast<std::size_t>(x) * ch;
    for (int c = 0; c < ch; ++c) {
      a[c] += (1 - av) * ((1 - au) * ra[xa * ch + c] + au * ra[xb * ch + c]) +
              av * ((1 - au) * rb[xa * ch + c] + au * rb[xb * ch + c]);
    }
  }
}

// Sub-samples per row window so that the image moves at most `max_step_px` between them,
// probed at the corners and the centre.
int RenderSubsamples(const CameraMotion& rotation, const Camera& camera,
                     const WalkingClipOptions& o, const Exposure& e) {
  const Eigen::Matrix3d K = camera.K(), K_inv = K.inverse();
  double largest_px = 0;
  constexpr int kProbe = 32;
  for (double y : {0.0, (camera.height - 1) / 2.0, camera.height - 1.0}) {
    for (double x : {0.0, (camera.width - 1) / 2.0, camera.width - 1.0}) {
      const int64_t row_start = e.RowStartNs(y, camera.height);
      Eigen::Vector2d prev;
      for (int j = 0; j <= kProbe; ++j) {
        const int64_t t = row_start + e.duration_ns * j / kProbe;
        const Eigen::Matrix3d R = rotation.WorldFromCam(t).toRotationMatrix();
        const Eigen::Vector3d d = R * (K_inv * Eigen::Vector3d(x, y, 1.0));
        const Eigen::Vector3d c = WalkingPosition(o, t);
        const Eigen::Vector3d X = c + (o.plane_depth_m - c.z()) / d.z() * d;
        const Eigen::Vector2d q(X.x() / o.plane_depth_m * K(0, 0),
                                X.y() / o.plane_depth_m * K(1, 1));
        if (j > 0) largest_px = std::max(largest_px, (q - prev).norm());
        prev = q;
      }
    }
  }
  return std::clamp(static_cast<int>(std::ceil(largest_px / o.max_step_px)), 8, 4096);
}

SimulatedFrame RenderFrame(const cv::Mat& texture, const CameraMotion& rotation,
                           const Camera& camera, const WalkingClipOptions& o, const Exposure& e) {
  const int w = camera.width, h = camera.height, ch = texture.channels();
  const int n = RenderSubsamples(rotation, camera, o, e);
  SimulatedFrame frame;
  frame.exposure = e;
  frame.blurred.create(h, w, texture.type());
  frame.sharp.create(h, w, texture.type());
  const int64_t t_ref = e.reference_ns();
  const Eigen::Matrix3d R_ref = rotation.WorldFromCam(t_ref).toRotationMatrix();
  const Eigen::Vector3d c_ref = WalkingPosition(o, t_ref);
#pragma omp parallel for schedule(dynamic, 4)
  for (int y = 0; y < h; ++y) {
    std::vector<double> acc(static_cast<std::size_t>(w) * ch, 0.0);
    const int64_t row_start = e.RowStartNs(y, h);
    for (int j = 0; j < n; ++j) {
      const int64_t t =
          row_start + static_cast<int64_t>(std::llround((j + 0.5) / n * e.duration_ns));
      AccumulateRowView(texture, camera, rotation.WorldFromCam(t).toRotationMatrix(),
                        WalkingPosition(o, t), o.plane_depth_m, y, acc.data());
    }
    float* blurred = frame.blurred.ptr<float>(y);
    for (std::size_t i = 0; i < acc.size(); ++i) blurred[i] = static_cast<float>(acc[i] / n);
    std::fill(acc.begin(), acc.end(), 0.0);
    AccumulateRowView(texture, camera, R_ref, c_ref, o.plane_depth_m, y, acc.data());
    float* sharp = frame.sharp.ptr<float>(y);
    for (std::size_t i = 0; i < acc.size(); ++i) sharp[i] = static_cast<float>(acc[i]);
  }
  return frame;
}

}  // namespace

std::vector<SimulatedFrame> SimulateWalkingClip(const cv::Mat& texture,
                                                const CameraMotion& rotation, const Camera& camera,
                                                const WalkingClipOptions& o) {
  o.Validate();
  camera.Validate();
  // The plane is rendered through K alone; a distorting lens would be silently dropped.
  Require(camera.lens.is_pinhole(), "walking clip: only a pinhole camera is simulated, not a " +
                                        LensModelName(camera.lens.model) + " lens");
  Require(texture.type() == CV_32FC1 || texture.type() == CV_32FC3,
          "walking clip: the texture must be CV_32FC1 or CV_32FC3");
  Require(texture.cols >= 2 && texture.rows >= 2, "walking clip: the texture is too small");
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<float> noise(0.0f, static_cast<float>(o.noise_sigma));
  std::vector<SimulatedFrame> frames;
  for (int i = 0; i < o.frames; ++i) {
    Exposure e;
    e.start_ns = SecondsToNs(o.first_exposure_start_s + i / o.frame_rate_hz);
    e.duration_ns = SecondsToNs(o.exposure_s);
    e.readout_ns = camera.readout_ns;
    Require(rotation.begin_ns() <= e.start_ns && rotation.end_ns() >= e.end_ns(),
            "walking clip: the rotation does not cover frame " + std::to_string(i));
    SimulatedFrame f = RenderFrame(texture, rotation, camera, o, e);
    if (o.noise_sigma > 0) {
      float* p = f.blurred.ptr<float>();
      for (std::size_t k = 0; k < f.blurred.total() * f.blurred.channels(); ++k) p[k] += noise(rng);
    }
    frames.push_back(std::move(f));
  }
  return frames;
}

}  // namespace unshake
