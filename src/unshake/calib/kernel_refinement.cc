#include "unshake/calib/kernel_refinement.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "unshake/kernel/trajectory.h"
#include "unshake/restore/noise.h"
#include "unshake/util/errors.h"

namespace unshake {

void KernelRefinementOptions::Validate() const {
  Require(levels >= 1 && levels <= 6, "refinement levels must be in 1..6");
  Require(alternations >= 1, "refinement alternations must be at least 1");
  Require(cg_iterations >= 1, "refinement cg_iterations must be at least 1");
  Require(time_bins >= 1, "refinement time_bins must be at least 1");
  Require(reach_px >= 0 && reach_steps >= 1, "refinement reach must be non-negative, steps >= 1");
  Require(prior > 0, "refinement prior must be positive");
  Require(regions >= 1, "refinement regions must be at least 1");
  Require(latent_lambda > 0, "refinement latent_lambda must be positive");
  Require(keep_fraction > 0 && keep_fraction <= 1, "refinement keep_fraction must be in (0, 1]");
  Require(min_gain >= 0, "refinement min_gain must not be negative");
  Require(max_kernel_px >= 8, "refinement max_kernel_px must be at least 8");
}

namespace {

// The pose weights W(b, j): pose time node b (linear interpolation between nodes), displacement
// j of the (2r+1)² grid around the sensor's pose. The sensor's weights: 1 at the centre.
struct PoseGrid {
  int64_t start_ns = 0;
  double node_ns = 1;
  int nodes = 2;
  int r = 1;
  double spacing_px = 1;
  int offsets() const { return (2 * r + 1) * (2 * r + 1); }
  int size() const { return nodes * offsets(); }
  Eigen::Vector2d Offset(int j) const {
    const int side = 2 * r + 1;
    return spacing_px * Eigen::Vector2d(j % side - r, j / side - r);
  }
  std::vector<double> Sensor() const {
    std::vector<double> w(size(), 0.0);
    for (int b = 0; b < nodes; ++b) w[b * offsets() + offsets() / 2] = 1;
    return w;
  }
};

// A point whose kernel is rendered from the pose weights: its trajectory samples (full
// resolution), their weights and their place between pose time nodes.
struct Site {
  Eigen::Vector2d p;
  std::vector<Eigen::Vector2d> d;
  std::vector<double> weight;
  std::vector<int> node;
  std::vector<double> frac;
  double extent = 0;  // the largest |d| component
};

Site MakeSite(const CameraMotion& motion, const Camera& camera, const Exposure& exposure,
              const PoseGrid& grid, const Eigen::Vector2d& p) {
  Site s;
  s.p = p;
  const Trajectory t = DenseTrajectory(motion, camera, exposure, p, 0.25);
  const int n = static_cast<int>(t.displacement_px.size());
  double total = 0;
  for (double w : t.weight) total += std::max(0.0, w);
  const int64_t row_start = exposure.RowStartNs(p.y(), camera.height);
  for (int i = 0; i < n; ++i) {
    const double time = row_start + (i + 0.5) / n * exposure.duration_ns;
    const double f = std::clamp((time - grid.start_ns) / grid.node_ns, 0.0, grid.nodes - 1.0);
    const int b = std::min(grid.nodes - 2, static_cast<int>(std::floor(f)));
    s.d.push_back(t.displacement_px[i]);
    s.weight.push_back(std::max(0.0, t.weight[i]) / std::max(1e-300, total));
    s.node.push_back(b);
    s.frac.push_back(f - b);
    s.extent = std::max(
        {s.extent, std::fabs(t.displacement_px[i].x()), std::fabs(t.displacement_px[i].y())});
  }
  return s;
}

int KernelRadius(const Site& s, const PoseGrid& g, double scale, double shift_px = 0) {
  return static_cast<int>(
             std::ceil(scale * (s.extent + g.r * g.spacing_px * std::sqrt(2.0) + shift_px))) +
         1;
}

// Calls f(sample weight, node, offset, x, y) for every (sample, node side, offset) with its
// kernel-canvas position at `scale` (radius R, plus `shift` in full-resolution px).
template <typename F>
void ForEachSplat(const Site& s, const PoseGrid& g, double scale, int R,
                  const Eigen::Vector2d& shift, F&& f) {
  const int J = g.offsets();
  for (std::size_t i = 0; i < s.d.size(); ++i) {
    if (s.weight[i] <= 0) continue;
    for (int j = 0; j < J; ++j) {
      const Eigen::Vector2d q = R + scale * (s.d[i] + g.Offset(j) + shift).array();
      f(s.weight[i] * (1 - s.frac[i]), s.node[i] * J + j, q.x(), q.y());
      f(s.weight[i] * s.frac[i], (s.node[i] + 1) * J + j, q.x(), q.y());
    }
  }
}

cv::Mat Render(const std::vector<double>& w, const Site& s, const PoseGrid& g, double scale, int R,
               const Eigen::Vector2d& shift = Eigen::Vector2d::Zero()) {
  cv::Mat k = cv::Mat::zeros(2 * R + 1, 2 * R + 1, CV_64F);
  ForEachSplat(s, g, scale, R, shift, [&](double a, int index, double x, double y) {
    const double v = a * w[index];
    if (v == 0) return;
    const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
    if (x0 < 0 || y0 < 0 || x0 + 1 > 2 * R || y0 + 1 > 2 * R) return;
    const double ax = x - x0, ay = y - y0;
    k.at<double>(y0, x0) += v * (1 - ax) * (1 - ay);
    k.at<double>(y0, x0 + 1) += v * ax * (1 - ay);
    k.at<double>(y0 + 1, x0) += v * (1 - ax) * ay;
    k.at<double>(y0 + 1, x0 + 1) += v * ax * ay;
  });
  return k;
}

// The adjoint of Render: the gradient with respect to w of <G, Render(w)>.
void RenderAdjoint(const cv::Mat& G, const Site& s, const PoseGrid& g, double scale, int R,
                   std::vector<double>& out) {
  ForEachSplat(
      s, g, scale, R, Eigen::Vector2d::Zero(), [&](double a, int index, double x, double y) {
        if (a == 0) return;
        const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
        if (x0 < 0 || y0 < 0 || x0 + 1 > 2 * R || y0 + 1 > 2 * R) return;
        const double ax = x - x0, ay = y - y0;
        out[index] +=
            a *
            ((1 - ax) * (1 - ay) * G.at<double>(y0, x0) + ax * (1 - ay) * G.at<double>(y0, x0 + 1) +
             (1 - ax) * ay * G.at<double>(y0 + 1, x0) + ax * ay * G.at<double>(y0 + 1, x0 + 1));
      });
}

cv::Mat ToFloatKernel(const cv::Mat& k64) {
  cv::Mat k;
  const double total = cv::sum(k64)[0];
  k64.convertTo(k, CV_32F, total > 0 ? 1.0 / total : 1.0);
  return k;
}

Eigen::Vector2d Centroid(const cv::Mat& k) {
  double sx = 0, sy = 0, s = 0;
  for (int y = 0; y < k.rows; ++y) {
    for (int x = 0; x < k.cols; ++x) {
      const double v = k.at<double>(y, x);
      sx += v * x;
      sy += v * y;
      s += v;
    }
  }
  return s > 0 ? Eigen::Vector2d(sx / s, sy / s) : Eigen::Vector2d::Zero();
}

// The N×N spectrum of a kernel (radius R) with its centre at the origin.
cv::Mat KernelDft(const cv::Mat& k, int N) {
  cv::Mat pad = cv::Mat::zeros(N, N, CV_64F);
  const int R = k.rows / 2;
  for (int y = 0; y < k.rows; ++y) {
    for (int x = 0; x < k.cols; ++x)
      pad.at<double>((y - R + N) % N, (x - R + N) % N) = k.at<double>(y, x);
  }
  cv::Mat f;
  cv::dft(pad, f);
  return f;
}

cv::Mat Idft(const cv::Mat& f) {
  cv::Mat out;
  cv::dft(f, out, cv::DFT_INVERSE | cv::DFT_REAL_OUTPUT | cv::DFT_SCALE);
  return out;
}

// One fitting region at one pyramid level.
struct Region {
  Site site;
  int R = 1;          // kernel radius at this level
  int N = 0;          // FFT side
  cv::Mat blurred;    // CV_64F N×N
  cv::Mat mask;       // CV_64F: 1 where the data term counts
  cv::Mat grad_b[2];  // ∇B, masked
  cv::Mat fx[2];      // spectra of the latent's (thresholded) gradients
};

cv::Mat Gradient(const cv::Mat& x, int axis) {
  cv::Mat g(x.size(), CV_64F);
  for (int y = 0; y < x.rows; ++y) {
    for (int c = 0; c < x.cols; ++c) {
      const double v = x.at<double>(y, c);
      g.at<double>(y, c) =
          (axis == 0 ? x.at<double>(y, (c + 1) % x.cols) : x.at<double>((y + 1) % x.rows, c)) - v;
    }
  }
  return g;
}

// Latent step: Wiener with a gradient prior on the tapered region, then only the strongest
// gradients kept (the usual prediction step of kernel estimation: a latent that simply
// explains B with the current kernel would keep the kernel where it is).
// Returns the masked energy of the kept gradients.
double LatentStep(Region& r, const cv::Mat& kernel, double lambda, double keep_fraction) {
  const int N = r.N;
  cv::Mat b = r.blurred.clone();
  const double mean = cv::mean(b)[0];
  // Taper the outer margin to the mean (the FFT is periodic).
  for (int y = 0; y < N; ++y) {
    for (int x = 0; x < N; ++x) {
      const int e = std::min({x, y, N - 1 - x, N - 1 - y});
      const double t = e >= r.R ? 1.0 : 0.5 - 0.5 * std::cos(M_PI * (e + 0.5) / r.R);
      b.at<double>(y, x) = mean + (b.at<double>(y, x) - mean) * t;
    }
  }
  // X = conj(K) B / (|K|² + λ|D|²), in OpenCV's packed layout via complex planes.
  cv::Mat cb, ck;
  cv::dft(b, cb, cv::DFT_COMPLEX_OUTPUT);
  cv::Mat pad = cv::Mat::zeros(N, N, CV_64F);
  const int R = kernel.rows / 2;
  for (int y = 0; y < kernel.rows; ++y)
    for (int x = 0; x < kernel.cols; ++x)
      pad.at<double>((y - R + N) % N, (x - R + N) % N) = kernel.at<double>(y, x);
  cv::dft(pad, ck, cv::DFT_COMPLEX_OUTPUT);
  cv::Mat cx(N, N, CV_64FC2);
  for (int v = 0; v < N; ++v) {
    for (int u = 0; u < N; ++u) {
      const cv::Vec2d K = ck.at<cv::Vec2d>(v, u), B = cb.at<cv::Vec2d>(v, u);
      const double d2 = 4 - 2 * std::cos(2 * M_PI * u / N) - 2 * std::cos(2 * M_PI * v / N);
      const double den = K[0] * K[0] + K[1] * K[1] + lambda * d2;
      // conj(K) * B
      cx.at<cv::Vec2d>(v, u) =
          cv::Vec2d((K[0] * B[0] + K[1] * B[1]) / den, (K[0] * B[1] - K[1] * B[0]) / den);
    }
  }
  cv::Mat x;
  cv::dft(cx, x, cv::DFT_INVERSE | cv::DFT_REAL_OUTPUT | cv::DFT_SCALE);
  cv::Mat g[2] = {Gradient(x, 0), Gradient(x, 1)};
  std::vector<double> magnitude;
  for (int y = 0; y < N; ++y)
    for (int c = 0; c < N; ++c)
      magnitude.push_back(std::hypot(g[0].at<double>(y, c), g[1].at<double>(y, c)));
  const std::size_t k = std::min(magnitude.size() - 1,
                                 static_cast<std::size_t>((1 - keep_fraction) * magnitude.size()));
  std::nth_element(magnitude.begin(), magnitude.begin() + k, magnitude.end());
  const double threshold = magnitude[k];
  for (int y = 0; y < N; ++y) {
    for (int c = 0; c < N; ++c) {
      if (std::hypot(g[0].at<double>(y, c), g[1].at<double>(y, c)) < threshold) {
        g[0].at<double>(y, c) = g[1].at<double>(y, c) = 0;
      }
    }
  }
  double energy = 0;
  for (int a = 0; a < 2; ++a) {
    cv::dft(g[a], r.fx[a]);
    energy += cv::sum(g[a].mul(g[a]).mul(r.mask))[0];
  }
  return energy;
}

// (AᵀMA) w over all regions: render, convolve with the latent gradients, mask, correlate back.
std::vector<double> NormalOperator(const std::vector<Region>& regions, const PoseGrid& g,
                                   double scale, const std::vector<double>& w) {
  std::vector<double> out(w.size(), 0.0);
  for (const Region& r : regions) {
    const cv::Mat fk = KernelDft(Render(w, r.site, g, scale, r.R), r.N);
    cv::Mat G = cv::Mat::zeros(2 * r.R + 1, 2 * r.R + 1, CV_64F);
    for (int a = 0; a < 2; ++a) {
      cv::Mat f, fr, corr;
      cv::mulSpectrums(r.fx[a], fk, f, 0);
      const cv::Mat residual = Idft(f).mul(r.mask);
      cv::dft(residual, fr);
      cv::mulSpectrums(fr, r.fx[a], f, 0, true);
      corr = Idft(f);
      for (int y = 0; y < G.rows; ++y)
        for (int x = 0; x < G.cols; ++x)
          G.at<double>(y, x) += corr.at<double>((y - r.R + r.N) % r.N, (x - r.R + r.N) % r.N);
    }
    RenderAdjoint(G, r.site, g, scale, r.R, out);
  }
  return out;
}

// Aᵀ M ∇B.
std::vector<double> RightHandSide(const std::vector<Region>& regions, const PoseGrid& g,
                                  double scale, std::size_t size) {
  std::vector<double> out(size, 0.0);
  for (const Region& r : regions) {
    cv::Mat G = cv::Mat::zeros(2 * r.R + 1, 2 * r.R + 1, CV_64F);
    for (int a = 0; a < 2; ++a) {
      cv::Mat fb, f;
      cv::dft(r.grad_b[a], fb);
      cv::mulSpectrums(fb, r.fx[a], f, 0, true);
      const cv::Mat corr = Idft(f);
      for (int y = 0; y < G.rows; ++y)
        for (int x = 0; x < G.cols; ++x)
          G.at<double>(y, x) += corr.at<double>((y - r.R + r.N) % r.N, (x - r.R + r.N) % r.N);
    }
    RenderAdjoint(G, r.site, g, scale, r.R, out);
  }
  return out;
}

double Dot(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

// Edge-rich, unsaturated windows (smallest structure-tensor eigenvalue), overlapping at most half.
std::vector<cv::Rect> ChooseRegions(const cv::Mat& grey, int side, int count) {
  cv::Mat gx, gy;
  cv::Sobel(grey, gx, CV_32F, 1, 0);
  cv::Sobel(grey, gy, CV_32F, 0, 1);
  const cv::Mat saturated = grey > 0.98f;
  struct Candidate {
    cv::Rect rect;
    double score;
  };
  std::vector<Candidate> candidates;
  const int stride = std::max(8, side / 4);
  for (int y = 0; y + side <= grey.rows; y += stride) {
    for (int x = 0; x + side <= grey.cols; x += stride) {
      const cv::Rect r(x, y, side, side);
      if (cv::countNonZero(saturated(r)) > 0.01 * side * side) continue;
      const double a = cv::sum(gx(r).mul(gx(r)))[0], b = cv::sum(gx(r).mul(gy(r)))[0],
                   c = cv::sum(gy(r).mul(gy(r)))[0];
      candidates.push_back({r, 0.5 * (a + c) - std::sqrt(0.25 * (a - c) * (a - c) + b * b)});
    }
  }
  std::sort(candidates.begin(), candidates.end(),
            [](auto& a, auto& b) { return a.score > b.score; });
  std::vector<cv::Rect> out;
  for (const Candidate& c : candidates) {
    if (static_cast<int>(out.size()) >= count) break;
    bool overlaps = false;
    for (const cv::Rect& r : out) overlaps |= (r & c.rect).area() > 0.5 * side * side;
    if (!overlaps) out.push_back(c.rect);
  }
  return out;
}

// A square, even-sided crop of `side` around `centre`, inside the image.
cv::Rect CropAround(const cv::Size& size, const Eigen::Vector2d& centre, int side) {
  side = std::min({side, size.width, size.height});
  side -= side % 2;
  const int x =
      std::clamp(static_cast<int>(std::lround(centre.x() - side / 2.0)), 0, size.width - side);
  const int y =
      std::clamp(static_cast<int>(std::lround(centre.y() - side / 2.0)), 0, size.height - side);
  return {x, y, side, side};
}

}  // namespace

KernelRefinementResult RefineKernelField(const cv::Mat& blurred, const CameraMotion& motion,
                                         const Camera& camera, const Exposure& exposure,
                                         const KernelField& sensor,
                                         const KernelRefinementOptions& options) {
  options.Validate();
  Require(blurred.type() == CV_32FC1 || blurred.type() == CV_32FC3,
          "kernel refinement needs a linear CV_32FC1 or CV_32FC3 photo");
  Require(blurred.cols == camera.width && blurred.rows == camera.height &&
              sensor.width() == camera.width && sensor.height() == camera.height,
          "photo, camera and kernel field sizes differ");
  const auto started = std::chrono::steady_clock::now();
  KernelRefinementResult result;
  result.field = sensor;
  KernelRefinementSummary& summary = result.summary;
  summary.tiles = sensor.size();

  PoseGrid grid;
  grid.start_ns = exposure.start_ns;
  grid.node_ns = static_cast<double>(exposure.duration_ns) / options.time_bins;
  grid.nodes =
      static_cast<int>(std::ceil((exposure.end_ns() - exposure.start_ns) / grid.node_ns)) + 1;
  grid.nodes = std::max(grid.nodes, 2);
  grid.r = options.reach_steps;
  grid.spacing_px = options.reach_px / options.reach_steps;
  const std::vector<double> w_sensor = grid.Sensor();
  std::vector<double> w = w_sensor;

  cv::Mat grey;
  if (blurred.channels() == 3)
    cv::cvtColor(blurred, grey, cv::COLOR_BGR2GRAY);
  else
    grey = blurred;
  double largest = 1;
  for (const cv::Mat& k : sensor.kernels())
    largest = std::max<double>(largest, std::max(k.rows, k.cols));
  const double work_scale = std::min(1.0, options.max_kernel_px / largest);
  summary.scale = work_scale;

  // Regions at the working scale, in full-resolution coordinates.
  const int region_px = std::max(64, static_cast<int>(std::ceil(3 * largest * work_scale)));
  cv::Mat grey_work;
  cv::resize(grey, grey_work, cv::Size(), work_scale, work_scale, cv::INTER_AREA);
  const double sx = static_cast<double>(grey_work.cols) / grey.cols;
  std::vector<Eigen::Vector2d> centres;
  for (const cv::Rect& r : ChooseRegions(
           grey_work, std::min({region_px, grey_work.cols, grey_work.rows}), options.regions)) {
    centres.emplace_back((r.x + r.width / 2.0) / sx, (r.y + r.height / 2.0) / sx);
  }
  summary.regions = static_cast<int>(centres.size());
  std::vector<Site> sites;
  for (const auto& c : centres) sites.push_back(MakeSite(motion, camera, exposure, grid, c));

  // Coarse to fine, √2 per level; the pose weights carry over (they do not depend on scale).
  for (int level = 0; level < options.levels && !sites.empty(); ++level) {
    const double scale = work_scale * std::pow(std::sqrt(0.5), options.levels - 1 - level);
    cv::Mat g;
    cv::resize(grey, g, cv::Size(), scale, scale, cv::INTER_AREA);
    const double s = static_cast<double>(g.cols) / grey.cols;
    std::vector<Region> regions;
    for (const Site& site : sites) {
      Region r;
      r.site = site;
      r.R = KernelRadius(site, grid, s);
      const int inner = std::max(32, static_cast<int>(std::ceil(region_px * s / work_scale)));
      r.N = cv::getOptimalDFTSize(inner + 2 * r.R);
      while (r.N % 2) r.N = cv::getOptimalDFTSize(r.N + 1);
      if (r.N > g.cols || r.N > g.rows) continue;
      const cv::Rect rect = CropAround(g.size(), s * site.p, r.N);
      if (rect.width != r.N) continue;
      g(rect).convertTo(r.blurred, CV_64F);
      r.mask = cv::Mat::zeros(r.N, r.N, CV_64F);
      r.mask(cv::Rect(r.R + 1, r.R + 1, r.N - 2 * r.R - 2, r.N - 2 * r.R - 2)).setTo(1.0);
      for (int a = 0; a < 2; ++a) r.grad_b[a] = Gradient(r.blurred, a).mul(r.mask);
      regions.push_back(std::move(r));
    }
    if (regions.empty()) continue;
    for (int it = 0; it < options.alternations; ++it) {
      double energy = 0;
      for (Region& r : regions)
        energy += LatentStep(r, Render(w, r.site, grid, s, r.R), options.latent_lambda,
                             options.keep_fraction);
      // γ relative to the data term's diagonal: a pose node carries ~1/time_bins of the kernel.
      const double gamma = options.prior * energy / (options.time_bins * options.time_bins);
      std::vector<double> b = RightHandSide(regions, grid, s, w.size());
      for (std::size_t i = 0; i < w.size(); ++i) b[i] += gamma * w_sensor[i];
      auto apply = [&](const std::vector<double>& v) {
        std::vector<double> h = NormalOperator(regions, grid, s, v);
        for (std::size_t i = 0; i < v.size(); ++i) h[i] += gamma * v[i];
        return h;
      };
      std::vector<double> res = apply(w);
      for (std::size_t i = 0; i < w.size(); ++i) res[i] = b[i] - res[i];
      std::vector<double> p = res;
      double rr = Dot(res, res);
      for (int k = 0; k < options.cg_iterations && rr > 1e-30; ++k) {
        const std::vector<double> hp = apply(p);
        const double alpha = rr / std::max(1e-300, Dot(p, hp));
        for (std::size_t i = 0; i < w.size(); ++i) {
          w[i] += alpha * p[i];
          res[i] -= alpha * hp[i];
        }
        const double rr_new = Dot(res, res);
        for (std::size_t i = 0; i < w.size(); ++i) p[i] = res[i] + rr_new / rr * p[i];
        rr = rr_new;
      }
      for (double& v : w) v = std::max(0.0, v);
    }
  }
  double change = 0, base = 0;
  for (std::size_t i = 0; i < w.size(); ++i) {
    change += std::fabs(w[i] - w_sensor[i]);
    base += w_sensor[i];
  }
  summary.weight_change = change / base;

  // Per tile: the refined kernel only where it scores better than the sensor's on the measure.
  const double sigma = EstimateNoiseSigma(grey_work);
  std::vector<cv::Mat> kernels = sensor.kernels();
  double cost_change = 0;
  for (int ty = 0; ty < sensor.tiles_y(); ++ty) {
    for (int tx = 0; tx < sensor.tiles_x(); ++tx) {
      const Site site = MakeSite(motion, camera, exposure, grid, sensor.TileCentre(tx, ty));
      const int R = KernelRadius(site, grid, sx);
      const cv::Mat k0 = Render(w_sensor, site, grid, sx, R), k1 = Render(w, site, grid, sx, R);
      // Same centroid as the sensor's: a shifted latent would cost more than the shape gains.
      const Eigen::Vector2d shift = (Centroid(k0) - Centroid(k1)) / sx;
      const cv::Mat k1c =
          Render(w, site, grid, sx, KernelRadius(site, grid, sx, shift.norm()), shift);
      const int side = cv::getOptimalDFTSize(std::max(64, 3 * k1c.rows));
      const cv::Rect crop = CropAround(grey_work.size(), sx * site.p, side);
      if (crop.width < std::max(32, k1c.rows)) continue;
      const cv::Mat patch = grey_work(crop).clone();
      const double c0 = PatchBlurCost(patch, ToFloatKernel(k0), options.measure, sigma);
      const double c1 = PatchBlurCost(patch, ToFloatKernel(k1c), options.measure, sigma);
      if (!(c1 < c0 - options.min_gain * std::fabs(c0))) continue;
      ++summary.refined;
      cost_change += c1 - c0;
      const cv::Mat full =
          Render(w, site, grid, 1.0, KernelRadius(site, grid, 1.0, shift.norm()), shift);
      kernels[ty * sensor.tiles_x() + tx] = ToFloatKernel(full);
    }
  }
  summary.mean_cost_change = summary.refined > 0 ? cost_change / summary.refined : 0;
  result.field =
      KernelField(sensor.width(), sensor.height(), sensor.tiles_x(), sensor.tiles_y(), kernels);
  summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return result;
}

}  // namespace unshake
