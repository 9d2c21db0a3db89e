#include "unshake/image/metrics.h"

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "unshake/util/errors.h"

namespace unshake {

static void Trim(const cv::Mat& a, const cv::Mat& b, int border, cv::Mat& ta, cv::Mat& tb) {
  Require(a.size() == b.size() && a.type() == b.type(),
          "images to compare differ in size or channels");
  Require(border >= 0 && 2 * border < std::min(a.rows, a.cols), "border too large");
  const cv::Rect r(border, border, a.cols - 2 * border, a.rows - 2 * border);
  a(r).convertTo(ta, CV_64F);
  b(r).convertTo(tb, CV_64F);
}

double Psnr(const cv::Mat& reference, const cv::Mat& image, int border) {
  cv::Mat a, b;
  Trim(reference, image, border, a, b);
  const cv::Mat d = a.reshape(1) - b.reshape(1);
  const cv::Scalar sq = cv::sum(d.mul(d));
  const double mse =
      (sq[0] + sq[1] + sq[2] + sq[3]) / (static_cast<double>(d.total()) * d.channels());
  return mse <= 0 ? 99.0 : 10.0 * std::log10(1.0 / mse);
}

// SSIM of one channel.
static double SsimChannel(const cv::Mat& a, const cv::Mat& b) {
  constexpr double c1 = 0.01 * 0.01, c2 = 0.03 * 0.03;
  const cv::Size win(11, 11);
  cv::Mat mu_a, mu_b, aa, bb, ab;
  cv::GaussianBlur(a, mu_a, win, 1.5);
  cv::GaussianBlur(b, mu_b, win, 1.5);
  cv::GaussianBlur(a.mul(a), aa, win, 1.5);
  cv::GaussianBlur(b.mul(b), bb, win, 1.5);
  cv::GaussianBlur(a.mul(b), ab, win, 1.5);
  const cv::Mat mu_aa = mu_a.mul(mu_a), mu_bb = mu_b.mul(mu_b), mu_ab = mu_a.mul(mu_b);
  cv::Mat num = (2 * mu_ab + c1).mul(2 * (ab - mu_ab) + c2);
  cv::Mat den = (mu_aa + mu_bb + c1).mul((aa - mu_aa) + (bb - mu_bb) + c2);
  cv::Mat map;
  cv::divide(num, den, map);
  return cv::mean(map)[0];
}

double Ssim(const cv::Mat& reference, const cv::Mat& image, int border) {
  cv::Mat a, b;
  Trim(reference, image, border, a, b);
  std::vector<cv::Mat> ca, cb;
  cv::split(a, ca);
  cv::split(b, cb);
  double total = 0;
  for (std::size_t c = 0; c < ca.size(); ++c) total += SsimChannel(ca[c], cb[c]);
  return total / ca.size();
}

}  // namespace unshake
