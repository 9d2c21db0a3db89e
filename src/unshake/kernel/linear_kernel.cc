#include "unshake/kernel/linear_kernel.h"

#include <cmath>
#include <sstream>

#include "unshake/kernel/blur_limits.h"
#include "unshake/kernel/psf.h"
#include "unshake/util/errors.h"

namespace unshake {

ShutterTimeline ShutterTimeline::Plain(int64_t exposure_ns) {
  ShutterTimeline s;
  s.exposure_ns = exposure_ns;
  s.Validate();
  return s;
}

ShutterTimeline ShutterTimeline::Coded(const FlutterCode& code, int64_t chop_ns) {
  ShutterTimeline s;
  s.code = code.bits;
  s.chop_ns = chop_ns;
  s.Validate();
  return s;
}

void ShutterTimeline::Validate() const {
  if (coded()) {
    Require(chop_ns > 0, "shutter: chop length must be positive");
    bool any = false;
    for (uint8_t b : code) {
      Require(b == 0 || b == 1, "shutter: code bits must be 0 or 1");
      any = any || b == 1;
    }
    Require(any, "shutter: the code has no open chop");
    Require(exposure_ns == 0, "shutter: give either a code or a plain exposure, not both");
  } else {
    Require(exposure_ns > 0, "shutter: exposure must be positive");
  }
}

int64_t ShutterTimeline::window_ns() const {
  return coded() ? static_cast<int64_t>(code.size()) * chop_ns : exposure_ns;
}

int64_t ShutterTimeline::open_ns() const {
  if (!coded()) return exposure_ns;
  int64_t open = 0;
  for (uint8_t b : code) open += b ? chop_ns : 0;
  return open;
}

std::vector<std::pair<int64_t, int64_t>> ShutterTimeline::OpenIntervalsNs() const {
  const int64_t w = window_ns();
  if (!coded()) return {{-w / 2, w - w / 2}};
  std::vector<std::pair<int64_t, int64_t>> out;
  for (std::size_t j = 0; j < code.size(); ++j) {
    if (!code[j]) continue;
    const int64_t b = static_cast<int64_t>(j) * chop_ns - w / 2;
    if (!out.empty() && out.back().second == b) {
      out.back().second = b + chop_ns;  // merge runs of open chops
    } else {
      out.push_back({b, b + chop_ns});
    }
  }
  return out;
}

std::string ShutterTimeline::Describe() const {
  std::ostringstream s;
  if (coded()) {
    s << "flutter code of " << code.size() << " chops x " << chop_ns * 1e-6 << " ms ("
      << open_ns() * 1e-6 << " ms open of " << window_ns() * 1e-6 << " ms)";
  } else {
    s << "plain exposure of " << exposure_ns * 1e-6 << " ms";
  }
  return s.str();
}

void LinearKernelOptions::Validate() const {
  Require(max_step_px > 0 && max_step_px <= 1, "linear kernel: max step must be in (0, 1] px");
}

double LinearBlurLengthPx(const Eigen::Vector2d& velocity_px_s, const ShutterTimeline& shutter) {
  return velocity_px_s.norm() * shutter.window_ns() * 1e-9;
}

cv::Mat LinearKernel(const Eigen::Vector2d& velocity_px_s, const ShutterTimeline& shutter,
                     const LinearKernelOptions& options) {
  shutter.Validate();
  options.Validate();
  Require(velocity_px_s.allFinite(), "linear kernel: velocity must be finite");
  const double speed = velocity_px_s.norm();
  // The blur's length bounds the samples and the kernel: check it before making either.
  const double length_px = LinearBlurLengthPx(velocity_px_s, shutter);
  Require(std::isfinite(length_px) && length_px <= kMaxBlurExtentPx,
          "linear kernel: a blur of " + std::to_string(length_px) + " px is over the limit of " +
              std::to_string(static_cast<int>(kMaxBlurExtentPx)) +
              " px (check the frame interval and the exposure)");
  Trajectory trajectory;
  for (const auto& [begin_ns, end_ns] : shutter.OpenIntervalsNs()) {
    const double duration_s = (end_ns - begin_ns) * 1e-9;
    // Midpoint samples, at most max_step apart, each standing for an equal share of time.
    const int samples =
        std::max(1, static_cast<int>(std::ceil(speed * duration_s / options.max_step_px)));
    for (int i = 0; i < samples; ++i) {
      const double t_s = begin_ns * 1e-9 + (i + 0.5) * duration_s / samples;
      trajectory.displacement_px.push_back(velocity_px_s * t_s);
      trajectory.weight.push_back(duration_s / samples);
    }
  }
  return RasterizePsf(trajectory);
}

}  // namespace unshake
