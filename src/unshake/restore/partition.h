// A smooth partition of unity over a kernel field's tiles, and the FFT window each tile's
// deconvolution needs: the tile, its blending band, and a margin that absorbs wrap-around.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "unshake/kernel/kernel_field.h"

namespace unshake {

struct TileWindow {
  cv::Rect support;  // where the tile's weight is non-zero (inside the image)
  cv::Rect window;   // the FFT window (may extend past the image), fast sizes
  int taper = 0;     // width of the faded rim of the window
};

class Partition {
 public:
  explicit Partition(const KernelField& field);

  // The window for tile (tx, ty) deconvolved with `kernel`. A `masked` window (solved with the
  // masked data term, whose rim of max(r, taper) is unobserved) needs no margin for the taper.
  TileWindow Window(int tx, int ty, const cv::Mat& kernel, bool masked = false) const;
  // out(support) += weight · window data (window-sized, row-major).
  void Accumulate(int tx, int ty, const TileWindow& win, const float* data, cv::Mat& out) const;
  // The tile's weight at pixel (x, y); the weights of all tiles sum to 1 everywhere.
  float Weight(int tx, int ty, int x, int y) const;

  int blend() const { return blend_; }

 private:
  // Weight along one axis for tile index i of n with boundaries b (n + 1 entries).
  float AxisWeight(const std::vector<int>& b, int i, int v) const;

  const KernelField& field_;
  std::vector<int> bx_, by_;
  int blend_;  // half-width of the band over which neighbouring tiles cross-fade
};

}  // namespace unshake
