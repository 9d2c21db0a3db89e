#include "unshake/restore/partition.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "unshake/image/fft.h"

namespace unshake {

Partition::Partition(const KernelField& field) : field_(field) {
  for (int tx = 0; tx <= field.tiles_x(); ++tx) {
    bx_.push_back(tx < field.tiles_x() ? field.TileRect(tx, 0).x : field.width());
  }
  for (int ty = 0; ty <= field.tiles_y(); ++ty) {
    by_.push_back(ty < field.tiles_y() ? field.TileRect(0, ty).y : field.height());
  }
  int smallest = std::min(field.width(), field.height());
  for (int tx = 0; tx < field.tiles_x(); ++tx) smallest = std::min(smallest, bx_[tx + 1] - bx_[tx]);
  for (int ty = 0; ty < field.tiles_y(); ++ty) smallest = std::min(smallest, by_[ty + 1] - by_[ty]);
  blend_ = std::clamp(smallest / 4, 1, 32);
}

float Partition::AxisWeight(const std::vector<int>& b, int i, int v) const {
  const int n = static_cast<int>(b.size()) - 1;
  auto rise = [this](double u) {  // 0 -> 1 across a band of 2·blend_ centred on a boundary
    u = std::clamp(u / (2.0 * blend_), 0.0, 1.0);
    return 0.5 - 0.5 * std::cos(std::numbers::pi * u);
  };
  double w = 1;
  if (i > 0) w *= rise(v + 0.5 - (b[i] - blend_));
  if (i < n - 1) w *= 1 - rise(v + 0.5 - (b[i + 1] - blend_));
  return static_cast<float>(w);
}

float Partition::Weight(int tx, int ty, int x, int y) const {
  return AxisWeight(bx_, tx, x) * AxisWeight(by_, ty, y);
}

TileWindow Partition::Window(int tx, int ty, const cv::Mat& kernel, bool masked) const {
  TileWindow w;
  const int x0 = tx > 0 ? bx_[tx] - blend_ : 0;
  const int x1 = tx < field_.tiles_x() - 1 ? bx_[tx + 1] + blend_ : field_.width();
  const int y0 = ty > 0 ? by_[ty] - blend_ : 0;
  const int y1 = ty < field_.tiles_y() - 1 ? by_[ty + 1] + blend_ : field_.height();
  w.support = cv::Rect(x0, y0, x1 - x0, y1 - y0);
  // The margin holds the faded rim plus room for the blur and the inverse filter's reach.
  const int r = std::max(kernel.cols, kernel.rows) / 2;
  w.taper = std::max(8, r / 2);
  // A masked window observes no pixel within max(r, taper) of its rim: r of observed data
  // around the support plus that rim suffice (12 MP photo: 20% fewer FFT pixels).
  const int margin = masked ? std::max(r, w.taper) + r + 4 : w.taper + 2 * r + 4;
  const int cols = EfficientFftSize(w.support.width + 2 * margin);
  const int rows = EfficientFftSize(w.support.height + 2 * margin);
  w.window =
      cv::Rect(x0 - (cols - w.support.width) / 2, y0 - (rows - w.support.height) / 2, cols, rows);
  return w;
}

void Partition::Accumulate(int tx, int ty, const TileWindow& win, const float* data,
                           cv::Mat& out) const {
  const cv::Rect& s = win.support;
  std::vector<float> wx(s.width);
  for (int x = 0; x < s.width; ++x) wx[x] = AxisWeight(bx_, tx, s.x + x);
  for (int y = 0; y < s.height; ++y) {
    const float wy = AxisWeight(by_, ty, s.y + y);
    const float* src = data + static_cast<std::size_t>(s.y + y - win.window.y) * win.window.width +
                       (s.x - win.window.x);
    float* dst = out.ptr<float>(s.y + y) + s.x;
    for (int x = 0; x < s.width; ++x) dst[x] += wy * wx[x] * src[x];
  }
}

}  // namespace unshake
