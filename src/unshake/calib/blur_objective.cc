#include "unshake/calib/blur_objective.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <stdexcept>

#include "unshake/calib/edge_patches.h"
#include "unshake/calib/spectral_fit.h"
#include "unshake/image/convolve.h"
#include "unshake/image/fft.h"
#include "unshake/kernel/blur_limits.h"
#include "unshake/kernel/psf.h"
#include "unshake/kernel/trajectory.h"
#include "unshake/motion/camera_motion.h"
#include "unshake/restore/noise.h"
#include "unshake/util/errors.h"

namespace unshake {

std::string BlurMeasureName(BlurMeasure measure) {
  switch (measure) {
    case BlurMeasure::kSpectralLikelihood:
      return "spectral";
    case BlurMeasure::kDeconvSparsity:
      return "sparsity";
    case BlurMeasure::kAutocorrelationPeak:
      return "autocorrelation";
  }
  return "?";
}

BlurMeasure ParseBlurMeasure(const std::string& name) {
  if (name == "spectral") return BlurMeasure::kSpectralLikelihood;
  if (name == "sparsity") return BlurMeasure::kDeconvSparsity;
  if (name == "autocorrelation") return BlurMeasure::kAutocorrelationPeak;
  throw std::invalid_argument("unknown blur measure '" + name +
                              "' (expected spectral, sparsity or autocorrelation)");
}

void BlurObjectiveOptions::Validate() const {
  Require(max_long_side_px >= 32, "max_long_side_px must be at least 32");
  Require(patches >= 1, "patches must be at least 1");
  Require(patch_px == 0 || patch_px >= 32, "patch_px must be 0 (auto) or at least 32");
  Require(min_patch_px >= 32, "min_patch_px must be at least 32");
  Require(spectrum_bands >= 1, "spectrum_bands must be at least 1");
  Require(expected_blur_px >= 0, "expected_blur_px must not be negative");
  Require(max_saturated_fraction >= 0 && max_saturated_fraction <= 1,
          "max_saturated_fraction must be in [0, 1]");
}

struct BlurPatch {
  cv::Rect rect;              // at the working scale
  Eigen::Vector2d centre;     // working-scale pixel coordinates
  std::vector<double> power;  // spectral: |FFT(w ∇x B)|² + |FFT(w ∇y B)|², in the bands' order
  ComplexBuffer spectrum;     // deconvolution measures: FFT of the tapered patch
  double texture = 0;
};

namespace {

// Separable window: Hann over the whole side (tukey = 0) or flat over the centre.
cv::Mat Window(int n, double flat_fraction) {
  cv::Mat w1(1, n, CV_32F);
  const double flat = flat_fraction * n, edge = (n - flat) / 2;
  for (int i = 0; i < n; ++i) {
    const double x = i + 0.5;
    double v = 1;
    if (x < edge)
      v = 0.5 - 0.5 * std::cos(M_PI * x / edge);
    else if (x > n - edge)
      v = 0.5 - 0.5 * std::cos(M_PI * (n - x) / edge);
    w1.at<float>(0, i) = static_cast<float>(v);
  }
  cv::Mat w = w1.t() * w1;
  return w;
}

}  // namespace

struct BlurObjective::Impl {
  const ImuLog* log;
  Camera camera;  // at the working scale
  Exposure exposure;
  BlurObjectiveOptions options;
  double scale = 1;
  int n = 64;
  double sigma = 0;
  double texture = 0;
  std::vector<BlurPatch> patches;
  std::vector<float> d2;  // |D(ω)|² of the forward differences, on the half spectrum
  std::vector<int> band;  // radial band of each frequency
  double window_energy = 0;
  std::optional<SpectralBands> spectral;  // the spectral measure's frequencies, by band

  // `sharp_levels`, when given (spectral measure only), receives the fitted sharp gradient
  // spectrum's level per band.
  double PatchCost(const BlurPatch& patch, const cv::Mat& kernel,
                   std::vector<double>* sharp_levels = nullptr) const;
  void InitSpectra();  // d2, band, window_energy (and `spectral`) for the patch side n and sigma
  void PreparePatch(const cv::Mat& work, const cv::Mat& gx, const cv::Mat& gy, BlurPatch& p) const;
};

std::optional<CameraMotion> MotionForParameters(const ImuLog& log, Exposure& exposure,
                                                const MotionParameters& parameters) {
  exposure.readout_ns = std::max<int64_t>(0, parameters.readout_ns);
  GyroIntegrationOptions gyro;
  gyro.cam_from_imu = parameters.cam_from_imu;
  gyro.time_offset_ns = parameters.time_offset_ns;
  gyro.gyro_bias_rad_s = parameters.gyro_bias_rad_s;
  try {
    return CameraMotion::FromGyro(log, exposure.start_ns, exposure.end_ns(), gyro);
  } catch (const std::invalid_argument&) {
    return std::nullopt;
  }
}

WorkingPhoto MakeWorkingPhoto(const cv::Mat& blurred, const Camera& camera, int max_long_side_px) {
  WorkingPhoto w;
  cv::Mat grey;
  if (blurred.channels() == 3) {
    cv::cvtColor(blurred, grey, cv::COLOR_BGR2GRAY);
  } else {
    grey = blurred;
  }
  w.scale =
      std::min(1.0, static_cast<double>(max_long_side_px) / std::max(blurred.cols, blurred.rows));
  if (w.scale < 1) {
    cv::resize(grey, w.grey, cv::Size(), w.scale, w.scale, cv::INTER_AREA);
    w.scale = static_cast<double>(w.grey.cols) / blurred.cols;
  } else {
    w.grey = grey.clone();
  }
  w.camera = camera.Scaled(w.scale);
  w.camera.width = w.grey.cols;
  w.camera.height = w.grey.rows;
  return w;
}

BlurObjective::BlurObjective(const cv::Mat& blurred, const ImuLog& log, const Camera& camera,
                             const Exposure& exposure, const BlurObjectiveOptions& options)
    : impl_(std::make_unique<Impl>()) {
  options.Validate();
  camera.Validate();
  exposure.Validate();
  Require(blurred.type() == CV_32FC1 || blurred.type() == CV_32FC3,
          "calibration needs a linear CV_32FC1 or CV_32FC3 photo");
  Require(blurred.cols == camera.width && blurred.rows == camera.height,
          "photo size differs from the camera's");
  Impl& m = *impl_;
  m.log = &log;
  m.exposure = exposure;
  m.options = options;
  WorkingPhoto photo = MakeWorkingPhoto(blurred, camera, options.max_long_side_px);
  const cv::Mat work = photo.grey;
  m.scale = photo.scale;
  m.camera = photo.camera;
  m.sigma = std::max(1e-4, EstimateNoiseSigma(work));

  int n = options.patch_px;
  if (n == 0) {
    const double blur = options.expected_blur_px * m.scale;
    n = std::clamp(FastFftSize(static_cast<int>(std::ceil(2.5 * blur))), options.min_patch_px,
                   std::max(options.min_patch_px, 256));
  }
  n = PatchSide(n, work.size());
  m.n = n;

  cv::Mat gx, gy;
  ForwardDifferences(work, gx, gy);
  for (const EdgePatch& e :
       ChooseEdgePatches(work, gx, gy, n, options.patches, options.max_saturated_fraction)) {
    BlurPatch p;
    p.rect = e.rect;
    p.centre = e.centre;
    p.texture = e.texture;
    m.patches.push_back(std::move(p));
  }
  Require(!m.patches.empty(), "the photo is too small to calibrate from");
  // Relative to what noise alone gives (2σ² per forward difference).
  for (const BlurPatch& p : m.patches)
    m.texture += p.texture / m.patches.size() / (2 * m.sigma * m.sigma);

  m.InitSpectra();
  for (BlurPatch& p : m.patches) m.PreparePatch(work, gx, gy, p);
}

void BlurObjective::Impl::InitSpectra() {
  const RealFft2d& fft = RealFft2d::Get(n, n);
  const int hc = fft.spectrum_cols();
  d2.resize(fft.spectrum_size());
  band.resize(fft.spectrum_size());
  for (int v = 0; v < n; ++v) {
    for (int u = 0; u < hc; ++u) {
      d2[v * hc + u] =
          static_cast<float>(4 - 2 * std::cos(2 * M_PI * u / n) - 2 * std::cos(2 * M_PI * v / n));
      const double fu = static_cast<double>(u) / n,
                   fv = static_cast<double>(std::min(v, n - v)) / n;
      const double r = std::min(0.5, std::sqrt(fu * fu + fv * fv)) / 0.5;  // 0..1
      band[v * hc + u] =
          std::min(options.spectrum_bands - 1, static_cast<int>(r * options.spectrum_bands));
    }
  }
  const cv::Mat hann = Window(n, 0.0);
  window_energy = cv::sum(hann.mul(hann))[0];
  if (options.measure == BlurMeasure::kSpectralLikelihood) {
    const double noise = sigma * sigma * window_energy;
    std::vector<double> noise_power(d2.size());
    for (std::size_t i = 0; i < d2.size(); ++i) noise_power[i] = noise * d2[i];
    spectral.emplace(band, options.spectrum_bands, noise_power);
  }
}

void BlurObjective::Impl::PreparePatch(const cv::Mat& work, const cv::Mat& gx, const cv::Mat& gy,
                                       BlurPatch& p) const {
  const RealFft2d& fft = RealFft2d::Get(n, n);
  RealBuffer scratch;
  ComplexBuffer sx, sy;
  if (options.measure == BlurMeasure::kSpectralLikelihood) {
    const cv::Mat hann = Window(n, 0.0);
    ForwardFft(fft, cv::Mat(gx(p.rect).mul(hann)), scratch, sx);
    ForwardFft(fft, cv::Mat(gy(p.rect).mul(hann)), scratch, sy);
    std::vector<double> power(sx.size());
    for (std::size_t i = 0; i < sx.size(); ++i) power[i] = std::norm(sx[i]) + std::norm(sy[i]);
    p.power = spectral->Gather(power);
  } else {
    const cv::Mat tukey = Window(n, 0.5);
    cv::Mat patch = work(p.rect).clone();
    const double mean = cv::mean(patch)[0];
    patch = (patch - mean).mul(tukey) + mean;
    ForwardFft(fft, patch, scratch, p.spectrum);
  }
}

double PatchBlurCost(const cv::Mat& patch, const cv::Mat& kernel, BlurMeasure measure,
                     double noise_sigma, int spectrum_bands) {
  Require(patch.type() == CV_32FC1 && patch.rows == patch.cols && patch.rows >= 32 &&
              patch.rows % 2 == 0,
          "PatchBlurCost needs a square, even-sided CV_32FC1 patch of at least 32 px");
  Require(kernel.type() == CV_32FC1, "PatchBlurCost needs a CV_32FC1 kernel");
  if (kernel.rows > patch.rows || kernel.cols > patch.cols)
    return std::numeric_limits<double>::infinity();
  BlurObjective::Impl m;
  m.options.measure = measure;
  m.options.spectrum_bands = spectrum_bands;
  m.n = patch.rows;
  m.sigma = std::max(1e-4, noise_sigma);
  m.InitSpectra();
  cv::Mat gx, gy;
  cv::Mat kx = (cv::Mat_<float>(1, 2) << -1, 1), ky = (cv::Mat_<float>(2, 1) << -1, 1);
  cv::filter2D(patch, gx, CV_32F, kx, cv::Point(0, 0), 0, cv::BORDER_REPLICATE);
  cv::filter2D(patch, gy, CV_32F, ky, cv::Point(0, 0), 0, cv::BORDER_REPLICATE);
  BlurPatch p;
  p.rect = cv::Rect(0, 0, m.n, m.n);
  m.PreparePatch(patch, gx, gy, p);
  return m.PatchCost(p, kernel);
}

BlurObjective::~BlurObjective() = default;

double BlurObjective::Impl::PatchCost(const BlurPatch& patch, const cv::Mat& kernel,
                                      std::vector<double>* sharp_levels) const {
  const RealFft2d& fft = RealFft2d::Get(n, n);
  const ComplexBuffer k = KernelSpectrum(kernel, n, n);
  const std::size_t size = k.size();
  if (options.measure == BlurMeasure::kSpectralLikelihood) {
    // The Hann window smooths the power spectrum by its own: taps [1, 4, 1] / 6 per axis.
    const int hc = n / 2 + 1;
    std::vector<double> raw(size), across(size), k2(size);
    for (std::size_t i = 0; i < size; ++i) raw[i] = std::norm(k[i]);
    for (int v = 0; v < n; ++v) {
      for (int u = 0; u < hc; ++u) {
        // |K|² at (v, u - 1) and (v, u + 1), using |K(v, -u)| = |K(-v, u)|.
        const double left = u > 0 ? raw[v * hc + u - 1] : raw[((n - v) % n) * hc + 1];
        const double right = u + 1 < hc ? raw[v * hc + u + 1] : raw[((n - v) % n) * hc + u - 1];
        across[v * hc + u] = (left + 4 * raw[v * hc + u] + right) / 6;
      }
    }
    for (int v = 0; v < n; ++v) {
      const int up = (v + n - 1) % n, down = (v + 1) % n;
      for (int u = 0; u < hc; ++u) {
        k2[v * hc + u] = (across[up * hc + u] + 4 * across[v * hc + u] + across[down * hc + u]) / 6;
      }
    }
    return SpectralNegLogLikelihood(*spectral, patch.power, spectral->Gather(k2), sharp_levels);
  }
  // Wiener deconvolution with a gradient prior, then a measure over the central half.
  const double lambda = std::max(2e-3, 30 * sigma * sigma);
  ComplexBuffer x(size);
  for (std::size_t i = 0; i < size; ++i) {
    x[i] = std::conj(k[i]) * patch.spectrum[i] /
           static_cast<float>((std::norm(k[i]) + lambda * d2[i]) * n * n);
  }
  RealBuffer latent(static_cast<std::size_t>(n) * n);
  fft.Inverse(x.data(), latent.data());
  const int lo = n / 4, hi = n - n / 4;
  if (options.measure == BlurMeasure::kDeconvSparsity) {
    double l1 = 0, l2 = 0;
    for (int y = lo; y < hi; ++y) {
      for (int xx = lo; xx < hi; ++xx) {
        const float c = latent[y * n + xx];
        const float dx = latent[y * n + xx + 1] - c, dy = latent[(y + 1) * n + xx] - c;
        l1 += std::fabs(dx) + std::fabs(dy);
        l2 += dx * dx + dy * dy;
      }
    }
    const double count = 2.0 * (hi - lo) * (hi - lo);
    return l1 / std::sqrt(std::max(1e-30, l2 * count));
  }
  // Autocorrelation of the derivatives of the central region (zero-padded to the grid).
  double cost = 0;
  for (int axis = 0; axis < 2; ++axis) {
    RealBuffer g(static_cast<std::size_t>(n) * n, 0.0f);
    for (int y = lo; y < hi; ++y) {
      for (int xx = lo; xx < hi; ++xx) {
        const float c = latent[y * n + xx];
        g[y * n + xx] = (axis == 0 ? latent[y * n + xx + 1] : latent[(y + 1) * n + xx]) - c;
      }
    }
    ComplexBuffer s(size);
    fft.Forward(g.data(), s.data());
    for (auto& v : s) v = Complex(std::norm(v), 0);
    RealBuffer ac(static_cast<std::size_t>(n) * n);
    fft.Inverse(s.data(), ac.data());
    const double peak = std::max(1e-30f, ac[0]);
    double side = 0;
    int count = 0;
    const int reach = n / 4;
    for (int dy = -reach; dy <= reach; ++dy) {
      for (int dx = -reach; dx <= reach; ++dx) {
        if (std::abs(dx) <= 1 && std::abs(dy) <= 1) continue;
        const float v = ac[((dy + n) % n) * n + (dx + n) % n];
        side += (v / peak) * (v / peak);
        ++count;
      }
    }
    cost += side / count;
  }
  return cost;
}

std::vector<double> BlurObjective::PatchCosts(const MotionParameters& parameters) const {
  return PatchCostsAndLevels(parameters, nullptr);
}

std::vector<double> BlurObjective::PatchCostsAndLevels(
    const MotionParameters& parameters, std::vector<std::vector<double>>* levels) const {
  const Impl& m = *impl_;
  std::vector<double> costs(m.patches.size(), std::numeric_limits<double>::infinity());
  if (levels) levels->assign(m.patches.size(), {});
  if (parameters.time_offset_ns < MinOffsetNs() || parameters.time_offset_ns > MaxOffsetNs()) {
    return costs;
  }
  Exposure exposure = m.exposure;
  const std::optional<CameraMotion> motion = MotionForParameters(*m.log, exposure, parameters);
  if (!motion) return costs;
#pragma omp parallel for schedule(dynamic) num_threads(2)
  for (std::size_t i = 0; i < m.patches.size(); ++i) {
    Trajectory trajectory = DenseTrajectory(*motion, m.camera, exposure, m.patches[i].centre, 0.25);
    // None of the measures sees a shift, so the kernel is centred to keep it small.
    trajectory.ShiftBy(trajectory.MeanPx());
    // Checked before rasterizing: an exception must not leave this OpenMP loop, and a
    // candidate's kernel of thousands of px would only be thrown away below.
    if (!BlurWithinLimits(trajectory) || trajectory.MaxExtentPx() > m.n) continue;
    const cv::Mat kernel = RasterizePsf(trajectory);
    if (kernel.rows > m.n || kernel.cols > m.n) continue;  // infinite: blur beyond the patch
    costs[i] = m.PatchCost(m.patches[i], kernel, levels ? &(*levels)[i] : nullptr);
  }
  return costs;
}

double BlurObjective::Detail(const MotionParameters& parameters) const {
  const int bands = impl_->options.spectrum_bands;
  if (impl_->options.measure != BlurMeasure::kSpectralLikelihood || bands < 2) return 1;
  std::vector<std::vector<double>> levels;
  PatchCostsAndLevels(parameters, &levels);
  std::vector<double> ratios;
  for (const std::vector<double>& s2 : levels) {
    if (s2.size() != static_cast<std::size_t>(bands)) continue;  // not evaluated
    double low = 0, high = 0;
    for (int b = 0; b < bands; ++b) (2 * b < bands ? low : high) += s2[b];
    const int low_bands = (bands + 1) / 2, high_bands = bands / 2;  // the mean level of each
    ratios.push_back((high / high_bands) / std::max(1e-300, low / low_bands));
  }
  if (ratios.empty()) return 0;
  std::nth_element(ratios.begin(), ratios.begin() + ratios.size() / 2, ratios.end());
  return ratios[ratios.size() / 2];
}

double BlurObjective::Cost(const MotionParameters& parameters) const {
  const std::vector<double> costs = PatchCosts(parameters);
  return std::accumulate(costs.begin(), costs.end(), 0.0) / costs.size();
}

int64_t BlurObjective::MinOffsetNs() const {
  const Exposure& e = impl_->exposure;
  return e.start_ns + e.duration_ns + e.readout_ns - impl_->log->end_ns();
}
int64_t BlurObjective::MaxOffsetNs() const {
  return impl_->exposure.start_ns - impl_->log->begin_ns();
}
double BlurObjective::scale() const { return impl_->scale; }
int BlurObjective::patch_px() const { return impl_->n; }
int BlurObjective::patches() const { return static_cast<int>(impl_->patches.size()); }
double BlurObjective::texture() const { return impl_->texture; }
double BlurObjective::noise_sigma() const { return impl_->sigma; }
std::vector<cv::Rect> BlurObjective::patch_rects() const {
  std::vector<cv::Rect> rects;
  for (const auto& p : impl_->patches) rects.push_back(p.rect);
  return rects;
}

}  // namespace unshake
