#include "unshake/image/montage.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "unshake/util/errors.h"

namespace unshake {

cv::Mat SideBySide(const std::vector<cv::Mat>& images, int gap) {
  Require(!images.empty(), "SideBySide needs at least one image");
  int height = 0, width = gap * (static_cast<int>(images.size()) - 1);
  for (const cv::Mat& im : images) {
    Require(im.depth() == CV_32F && (im.channels() == 1 || im.channels() == 3),
            "SideBySide needs CV_32F images with 1 or 3 channels");
    height = std::max(height, im.rows);
    width += im.cols;
  }
  cv::Mat canvas(height, width, CV_32FC3, cv::Scalar::all(1.0));
  int x = 0;
  for (const cv::Mat& im : images) {
    cv::Mat colour;
    if (im.channels() == 1)
      cv::cvtColor(im, colour, cv::COLOR_GRAY2BGR);
    else
      colour = im;
    colour.copyTo(canvas(cv::Rect(x, 0, im.cols, im.rows)));
    x += im.cols + gap;
  }
  return canvas;
}

}  // namespace unshake
