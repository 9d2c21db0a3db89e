#include "unshake/kernel/kernel_draw.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <string>

#include "unshake/util/errors.h"
#include "unshake/util/memory_budget.h"

namespace unshake {

void RequireKernelDrawingFits(int width, int height) {
  // The canvas is the camera's size (12 bytes a pixel): a camera JSON of 40000 x 30000 px
  // would ask for 14 GB. The limit is the image decoders' (MaxImagePixels).
  Require(static_cast<double>(width) * height <= MaxImagePixels(),
          "the kernel drawing would be " + std::to_string(width) + " x " + std::to_string(height) +
              " px, over the limit of " + std::to_string(static_cast<int>(MaxImagePixels() / 1e6)) +
              " MP of the " + MemoryBudgetText());
}

cv::Mat DrawKernelField(const KernelField& field, const cv::Mat& background) {
  RequireKernelDrawingFits(field.width(), field.height());
  cv::Mat canvas;
  if (background.empty()) {
    canvas = cv::Mat(field.height(), field.width(), CV_32FC3, cv::Scalar::all(0));
  } else {
    cv::Mat bg;
    if (background.channels() == 1)
      cv::cvtColor(background, bg, cv::COLOR_GRAY2BGR);
    else
      bg = background;
    cv::resize(bg, canvas, cv::Size(field.width(), field.height()));
    canvas.convertTo(canvas, CV_32F, 0.15);  // dimmed, so the kernels stand out
  }
  const cv::Scalar grid_colour(0.02, 0.05, 0.02);
  for (int ty = 0; ty < field.tiles_y(); ++ty) {
    for (int tx = 0; tx < field.tiles_x(); ++tx) {
      const cv::Rect tile = field.TileRect(tx, ty);
      cv::rectangle(canvas, tile, grid_colour, 1);
      const cv::Mat& k = field.kernel(tx, ty);
      double max_value;
      cv::minMaxLoc(k, nullptr, &max_value);
      // Enlarge small kernels so their shape can be seen, but keep them inside the tile.
      const int room = std::min(tile.width, tile.height) - 2;
      const int scale = std::max(1, std::min(room / std::max(k.cols, k.rows), 4));
      cv::Mat big;
      cv::resize(k, big, cv::Size(k.cols * scale, k.rows * scale), 0, 0, cv::INTER_NEAREST);
      big *= max_value > 0 ? 1.0 / max_value : 0.0;
      const Eigen::Vector2d c = field.TileCentre(tx, ty);
      const int x0 = static_cast<int>(c.x()) - big.cols / 2,
                y0 = static_cast<int>(c.y()) - big.rows / 2;
      for (int y = 0; y < big.rows; ++y) {
        const int py = y0 + y;
        if (py < 0 || py >= canvas.rows) continue;
        for (int x = 0; x < big.cols; ++x) {
          const int px = x0 + x;
          if (px < 0 || px >= canvas.cols) continue;
          const float v = big.at<float>(y, x);
          if (v <= 0) continue;
          cv::Vec3f& dst = canvas.at<cv::Vec3f>(py, px);
          // Warm colour map: dark red to white.
          dst = cv::Vec3f(std::max(dst[0], v * v),
                          std::max(dst[1], std::min(1.0f, 1.6f * v * v + 0.1f * v)),
                          std::max(dst[2], std::min(1.0f, 2.0f * v)));
        }
      }
    }
  }
  return canvas;
}

}  // namespace unshake
