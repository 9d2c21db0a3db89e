#include "unshake/restore/deconvolve.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <numeric>
#include <opencv2/imgproc.hpp>

#include "unshake/image/channels.h"
#include "unshake/image/convolve.h"
#include "unshake/restore/eff_solve.h"
#include "unshake/restore/noise.h"
#include "unshake/restore/partition.h"
#include "unshake/restore/window_solvers.h"
#include "unshake/util/errors.h"

namespace unshake {

DeconvMethod ParseDeconvMethod(const std::string& name) {
  if (name == "auto") return DeconvMethod::kAuto;
  if (name == "wiener") return DeconvMethod::kWiener;
  if (name == "gauss") return DeconvMethod::kGauss;
  if (name == "rl") return DeconvMethod::kRl;
  if (name == "hl") return DeconvMethod::kHl;
  throw std::invalid_argument("unknown method \"" + name + "\" (auto, wiener, gauss, rl, hl)");
}

std::string MethodName(DeconvMethod method) {
  switch (method) {
    case DeconvMethod::kAuto:
      return "auto";
    case DeconvMethod::kWiener:
      return "wiener";
    case DeconvMethod::kGauss:
      return "gauss";
    case DeconvMethod::kRl:
      return "rl";
    case DeconvMethod::kHl:
      return "hl";
  }
  return "?";
}

void DeconvOptions::Validate() const {
  Require(std::isnan(noise_sigma) == false, "deconvolution: noise sigma is NaN");
  Require(noise_sigma < 0.5, "deconvolution: noise sigma must be below 0.5 (images are in [0,1])");
  Require(!std::isnan(model_error_sigma) && model_error_sigma < 0.5,
          "deconvolution: model error sigma must be a number below 0.5 (< 0: automatic)");
  Require(!std::isnan(regularization), "deconvolution: regularization is NaN");
  // The solvers work in float: a positive weight below float's range (1e-320) became 0 there
  // after the double branch had chosen the regularized path, and the window solver segfaulted.
  Require(regularization <= 0 || (regularization >= 1e-12 && regularization <= 1e6),
          "deconvolution: regularization must be below 0 (automatic), 0, or in [1e-12, 1e6]");
  Require(iterations >= 0 && iterations <= 10000,
          "deconvolution: iterations must be in [0, 10000]");
  Require(hl_alpha > 0 && hl_alpha <= 1, "deconvolution: hyper-Laplacian alpha must be in (0, 1]");
  Require(hl_refill >= -1 && hl_refill <= 1, "deconvolution: hl_refill must be -1, 0 or 1");
  Require(cg_iterations <= 1000, "deconvolution: CG iterations must be at most 1000");
  Require(boundary_regularization_scale >= 1 && boundary_regularization_scale <= 1e6,
          "deconvolution: boundary regularization scale must be in [1, 1e6]");
  Require(saturation_level > 0, "deconvolution: saturation level must be positive");
  Require(chroma_regularization_scale > 0 && chroma_regularization_scale <= 1e4,
          "deconvolution: chroma regularization scale must be in (0, 1e4]");
  Require(rl_tv_weight >= 0 && rl_tv_weight < 0.1, "deconvolution: TV weight must be in [0, 0.1)");
  Require(forward_model == ForwardModel::kAuto || forward_model == ForwardModel::kTiles ||
              forward_model == ForwardModel::kEff,
          "deconvolution: unknown forward model");
  Require(hl_polish >= 0 && hl_polish <= 50, "deconvolution: hl polish must be in [0, 50]");
  Require(eff_iterations <= 200, "deconvolution: EFF iterations must be at most 200");
  Require(eff_steps <= 20, "deconvolution: EFF steps must be at most 20");
}

// The tiles' model error as a noise σ (linear light), where the exact model does not refine
// them. Measured (docs/restore.md, "Regularization for the tiles' model error"): on 1-6 MP
// mosaics blurred by phone-gyro windows with rolling shutter, +0.1 to +1.2 dB sRGB on each.
constexpr double kTiledModelErrorSigma = 0.003;
// Measured from 1 MP up. Below, the photo pipeline's restorations run the exact model, and a
// 0.24 MP gauss restoration on its kernel field's own tiles lost 0.8 dB with the allowance
// (CliResults' independent blur), so none.
constexpr double kModelErrorPixels = 0.5e6;

namespace {
// The allowance for the tiles' model error: none for one kernel everywhere (the tiles are
// exact), for the exact model's refinement, or for small images.
double AutoModelErrorSigma(const KernelField& field, ForwardModel model, DeconvMethod method) {
  const double pixels = static_cast<double>(field.width()) * field.height();
  if (pixels <= kModelErrorPixels || field.IsUniform() || UseEffModel(model, field, method)) {
    return 0;
  }
  return kTiledModelErrorSigma;
}
}  // namespace
// Up to here the masked border solve runs 8 CG iterations and hl refills the border data
// every step (+0.1-0.5 dB); above, 4 and none (the 1080p speed bar).
static constexpr double kRefillPixels = 1.1e6;
// Above this, hl runs 3 steps instead of 5 (measured in docs/restore.md).
constexpr double kFewHlStepsPixels = 3.2e6;
// Above this, 2 (12 MP uniform gauss: -0.09 dB, 18% less time; docs/restore.md).
static constexpr double kFewCgPixels = 6e6;

// Measured (docs/restore.md): hl beats gauss by 1.5-3 dB on every case of the issue-3 set, and
// at 6 and 12 MP by 3.6-5.1 dB sRGB, where gauss came out below the blurred input: at every size.
DeconvMethod ChooseMethod(const KernelField& /*field*/, double /*noise_sigma*/) {
  return DeconvMethod::kHl;
}

// λ for the quadratic priors: the noise power over the power of natural-image gradients in
// linear light, plus a floor for kernel error and quantization (tuned in docs/restore.md).
double AutoRegularization(DeconvMethod method, double sigma, const KernelField& /*field*/) {
  const double floor = method == DeconvMethod::kGauss ? 5e-4 : 6e-4;
  return 300.0 * sigma * sigma + floor;
}

double AutoHyperLaplacianWeight(double sigma, const KernelField& /*field*/) {
  return 1.0 / (15.0 * sigma * sigma + 2.5e-5);
}

namespace {
// Copies `rect` of a single-channel image into `out` (rect's size), reflecting outside.
void ExtractReflected(const cv::Mat& channel, const cv::Rect& rect, float* out) {
  std::vector<int> xs(rect.width);
  for (int x = 0; x < rect.width; ++x) {
    xs[x] = cv::borderInterpolate(rect.x + x, channel.cols, cv::BORDER_REFLECT);
  }
  for (int y = 0; y < rect.height; ++y) {
    const float* src =
        channel.ptr<float>(cv::borderInterpolate(rect.y + y, channel.rows, cv::BORDER_REFLECT));
    float* dst = out + static_cast<std::size_t>(y) * rect.width;
    for (int x = 0; x < rect.width; ++x) dst[x] = src[xs[x]];
  }
}

// Fades the outer `taper` pixels of a window towards its mean, so the periodic FFT sees no
// jump at the window's edges; the margin this disturbs is discarded.
void TaperToMean(float* w, int rows, int cols, int taper) {
  double sum = 0;
  for (int i = 0; i < rows * cols; ++i) sum += w[i];
  const float mean = static_cast<float>(sum / (rows * cols));
  auto ramp = [taper](int i, int n) {
    const int d = std::min(i, n - 1 - i);
    if (d >= taper) return 1.0f;
    return static_cast<float>(0.5 - 0.5 * std::cos(std::numbers::pi * (d + 0.5) / taper));
  };
  std::vector<float> rx(cols);
  for (int x = 0; x < cols; ++x) rx[x] = ramp(x, cols);
  for (int y = 0; y < rows; ++y) {
    const float ry = ramp(y, rows);
    float* row = w + static_cast<std::size_t>(y) * cols;
    for (int x = 0; x < cols; ++x) {
      const float a = ry * rx[x];
      row[x] = a * row[x] + (1 - a) * mean;
    }
  }
}

// The data mask of a window: 1 on observed, unclipped frame pixels at least the kernel's
// radius (and the taper) inside the window's rim (so the periodic blur of the latent never
// wraps into them, and no faded pixel is trusted).
void BuildMask(const cv::Mat& clipped, const cv::Rect& window, int rx, int ry, float* mask) {
  for (int y = 0; y < window.height; ++y) {
    float* row = mask + static_cast<std::size_t>(y) * window.width;
    const int fy = window.y + y;
    const bool y_ok = y >= ry && y < window.height - ry && fy >= 0 && fy < clipped.rows;
    const unsigned char* c = y_ok ? clipped.ptr<unsigned char>(fy) : nullptr;
    for (int x = 0; x < window.width; ++x) {
      const int fx = window.x + x;
      const bool ok =
          y_ok && x >= rx && x < window.width - rx && fx >= 0 && fx < clipped.cols && c[fx] == 0;
      row[x] = ok ? 1.0f : 0.0f;
    }
  }
}

// The orthonormal opponent transform of three channels, in place: (a+b+c)/√3, (a−c)/√2,
// (a−2b+c)/√6. Orthonormal, so white noise stays white with the same σ; `inverse` undoes it.
void OpponentTransform(std::vector<cv::Mat>& ch, bool inverse) {
  const float s3 = static_cast<float>(1 / std::sqrt(3.0)),
              s2 = static_cast<float>(1 / std::sqrt(2.0)),
              s6 = static_cast<float>(1 / std::sqrt(6.0));
  const int rows = ch[0].rows, cols = ch[0].cols;
#pragma omp parallel for schedule(static)
  for (int y = 0; y < rows; ++y) {
    float* p0 = ch[0].ptr<float>(y);
    float* p1 = ch[1].ptr<float>(y);
    float* p2 = ch[2].ptr<float>(y);
    for (int x = 0; x < cols; ++x) {
      const float a = p0[x], b = p1[x], c = p2[x];
      if (!inverse) {
        p0[x] = s3 * (a + b + c);
        p1[x] = s2 * (a - c);
        p2[x] = s6 * (a - 2 * b + c);
      } else {  // the transpose
        p0[x] = s3 * a + s2 * b + s6 * c;
        p1[x] = s3 * a - 2 * s6 * c;
        p2[x] = s3 * a - s2 * b + s6 * c;
      }
    }
  }
}

// The automatic choices of one call, resolved for this image (the measured rules above).
struct SolverSettings {
  double hl_weight = 0;  // hl's data weight (1/λ)
  double lambda = 0;     // λ of the quadratic priors
  int cg_iterations = 0;
  bool refill = false;  // hl refills the border data every step
  int hl_steps = 0;
};

// The noise σ, the method, λ, the CG iterations and the hl steps: into `summary` and returned.
SolverSettings ResolveSettings(const cv::Mat& blurred, const KernelField& field,
                               const DeconvOptions& options, DeconvSummary& summary) {
  SolverSettings set;
  summary.noise_sigma =
      options.noise_sigma >= 0 ? options.noise_sigma : EstimateNoiseSigma(blurred);
  summary.method = options.method == DeconvMethod::kAuto ? ChooseMethod(field, summary.noise_sigma)
                                                         : options.method;
  const bool hl = summary.method == DeconvMethod::kHl;
  summary.model_error_sigma =
      options.model_error_sigma >= 0
          ? options.model_error_sigma
          : AutoModelErrorSigma(field, options.forward_model, summary.method);
  const double sigma = std::hypot(summary.noise_sigma, summary.model_error_sigma);
  set.hl_weight = options.regularization > 0 && hl ? 1.0 / options.regularization
                                                   : AutoHyperLaplacianWeight(sigma, field);
  set.lambda = options.regularization >= 0 && !hl
                   ? options.regularization
                   : AutoRegularization(hl ? DeconvMethod::kGauss : summary.method, sigma, field);
  summary.regularization = hl ? 1.0 / set.hl_weight : set.lambda;
  const double pixels = static_cast<double>(field.width()) * field.height();
  set.cg_iterations = options.cg_iterations >= 0 ? options.cg_iterations
                      : pixels <= kRefillPixels  ? 8
                      : pixels <= kFewCgPixels   ? 4
                                                 : 2;
  set.refill = options.hl_refill < 0 ? pixels <= kRefillPixels : options.hl_refill > 0;
  // hl continuation steps (all ending at the same β): measured, refilling the border data
  // needs the early steps (5 instead of 8 lose 0.2 dB on the issue-3 set), without refill 5
  // steps from β = 22.6 match 8 from β = 1 (1080p: 32.82 vs 32.74 dB) at 5/8 of the FFTs.
  // Above kFewHlStepsPixels 3 from β = 181 (docs/restore.md: −0.01 to +0.77 dB sRGB on 4-12 MP
  // mosaics, where 2 MP lost 0.36 dB).
  set.hl_steps = !hl ? 0 : set.refill ? 8 : pixels > kFewHlStepsPixels ? 3 : 5;
  summary.iterations = options.iterations > 0 ? options.iterations : set.hl_steps;
  return set;
}

// Clipped pixels: the brightest channel at or above the saturation level (a CV_8U mask).
cv::Mat FindClipped(const cv::Mat& blurred, double saturation_level, DeconvSummary& summary) {
  cv::Mat brightest = blurred.reshape(1, blurred.total());
  cv::reduce(brightest, brightest, 1, cv::REDUCE_MAX);
  cv::Mat clipped = brightest.reshape(1, blurred.rows) >= saturation_level;
  summary.clipped_pixels = cv::countNonZero(clipped);
  return clipped;
}

// Per-tile constants, shared by the tile's channels.
struct TileConstants {
  TileWindow win;
  ComplexBuffer otf;
  const PriorSpectra* prior = nullptr;
  bool masked = false;  // solved with the masked (unknown-boundary) data term
};

// The tiled solve of one call: every tile's window solved per channel and blended into
// `outputs`. Tiles are solved in chunks, in parallel over tiles × channels with no barrier
// between neighbours; each window's result is kept and blended in afterwards in tile order, so
// no two threads write one pixel and the output does not depend on the schedule.
class TiledSolve {
 public:
  TiledSolve(const std::vector<cv::Mat>& channels, const cv::Mat& clipped, const KernelField& field,
             const DeconvOptions& options, const SolverSettings& set, const DeconvSummary& summary)
      : channels_(channels),
        clipped_(clipped),
        field_(field),
        options_(options),
        set_(set),
        summary_(summary),
        partition_(field),
        nch_(static_cast<int>(channels.size())),
        threads_(omp_get_max_threads()),
        scratch_(threads_),
        masks_(threads_),
        stats_(field.size()),
        masked_(field.size(), 0) {}

  // Solves every tile into `outputs` (zeroed images of the frame's size, one per channel).
  void Run(std::vector<cv::Mat>& outputs) {
    constexpr int kChunkTiles = 48;
    int done = 0;
    for (int first = 0; first < field_.size(); first += kChunkTiles) {
      std::vector<int> tiles;
      for (int t = first; t < std::min(field_.size(), first + kChunkTiles); ++t) {
        tiles.push_back(t);
      }
      const std::vector<TileConstants> constants = PrepareTiles(tiles);
      SolveWindows(tiles, constants);
      Blend(tiles, constants, outputs);
      done += static_cast<int>(tiles.size());
      ReportProgress(options_.progress, "restore", static_cast<double>(done) / field_.size());
    }
  }

  // The window counts and the masked windows' worst CG statistics.
  void Summarize(DeconvSummary& summary) const {
    summary.windows = field_.size() * nch_;
    for (int t = 0; t < field_.size(); ++t) {
      if (!masked_[t]) continue;
      summary.masked_windows += nch_;
      summary.cg_iterations = std::max(summary.cg_iterations, stats_[t].cg_iterations);
      summary.cg_residual = std::max(summary.cg_residual, stats_[t].cg_residual);
    }
  }

 private:
  // Each tile's window, kernel spectrum and prior, and whether it needs the masked solve.
  std::vector<TileConstants> PrepareTiles(const std::vector<int>& tiles) const {
    const cv::Rect frame(0, 0, field_.width(), field_.height());
    std::vector<TileConstants> constants(tiles.size());
    const int ntiles = static_cast<int>(tiles.size());
#pragma omp parallel for schedule(dynamic) if (ntiles > 1)
    for (int i = 0; i < ntiles; ++i) {
      const int tx = tiles[i] % field_.tiles_x(), ty = tiles[i] / field_.tiles_x();
      TileConstants& t = constants[i];
      const cv::Mat& kernel = field_.kernel(tx, ty);
      t.win = partition_.Window(tx, ty, kernel);
      // Clipped pixels matter where their wrong data can blur into the tile's support; those
      // further out in the margin only cost the expensive masked solve.
      const cv::Rect reach =
          cv::Rect(t.win.support.x - kernel.cols / 2, t.win.support.y - kernel.rows / 2,
                   t.win.support.width + kernel.cols - 1, t.win.support.height + kernel.rows - 1) &
          frame;
      t.masked = options_.unknown_boundary &&
                 ((t.win.window & frame) != t.win.window || cv::countNonZero(clipped_(reach)) > 0);
      if (t.masked) t.win = partition_.Window(tx, ty, kernel, true);
      const int rows = t.win.window.height, cols = t.win.window.width;
      t.otf = KernelSpectrum(field_.kernel(tx, ty), rows, cols);
      t.prior = &PriorSpectra::Get(rows, cols);
    }
    return constants;
  }

  int HlSteps() const { return options_.iterations > 0 ? options_.iterations : set_.hl_steps; }

  // The solver's inputs for one channel of one tile.
  WindowSetup Setup(const TileConstants& tc, int c, const RealFft2d& fft) const {
    WindowSetup setup;
    setup.fft = &fft;
    setup.otf = &tc.otf;
    setup.gradient_power = &tc.prior->gradient;
    setup.curvature_power = &tc.prior->curvature;
    const bool chroma = summary_.luma_chroma && c > 0;
    // The chroma channels get a quadratic prior (rl could not take their negative values).
    setup.method =
        chroma && summary_.method != DeconvMethod::kWiener ? DeconvMethod::kGauss : summary_.method;
    setup.regularization = set_.lambda * (chroma ? options_.chroma_regularization_scale : 1.0);
    setup.hl_weight = set_.hl_weight;
    setup.iterations = HlSteps();
    setup.hl_alpha = options_.hl_alpha;
    setup.cg_iterations = set_.cg_iterations;
    setup.rl_tv = options_.rl_tv;
    setup.hl_refill = set_.refill;
    setup.hl_polish = options_.hl_polish;
    setup.boundary_regularization_scale = options_.boundary_regularization_scale;
    setup.rl_tv_weight = options_.rl_tv_weight;
    return setup;
  }

  // Solves the windows of `tiles` × channels into results_ (item = tile index × nch + channel).
  void SolveWindows(const std::vector<int>& tiles, const std::vector<TileConstants>& constants) {
    const int items = static_cast<int>(tiles.size()) * nch_;
    // Split single transforms across threads only when there are fewer items than threads
    // and the windows are large: small multi-threaded FFTs are slower (and fragile under load).
    const bool large = field_.width() * static_cast<double>(field_.height()) / field_.size() >= 1e6;
    const int fft_threads = large ? std::max(1, threads_ / std::max(items, 1)) : 1;
    while (static_cast<int>(results_.size()) < items) {
      results_.push_back(std::make_unique<ScratchBuffer<float>>());
    }
    if (summary_.method == DeconvMethod::kHl) {
      ShrinkTable::Prepare(options_.hl_alpha, HlSteps());
    }
#pragma omp parallel for schedule(dynamic) if (items > 1)
    for (int item = 0; item < items; ++item) {
      const int tile = tiles[item / nch_], c = item % nch_;
      const int tx = tile % field_.tiles_x(), ty = tile / field_.tiles_x();
      const cv::Mat& kernel = field_.kernel(tx, ty);
      const TileConstants& tc = constants[item / nch_];
      const TileWindow& win = tc.win;
      const RealFft2d& fft = RealFft2d::Get(win.window.height, win.window.width, fft_threads);
      WindowSetup setup = Setup(tc, c, fft);
      const int thread = omp_get_thread_num();
      WindowScratch& s = scratch_[thread];
      const std::size_t npix = static_cast<std::size_t>(win.window.area());
      s.Reserve(npix, fft.spectrum_size());
      ScratchBuffer<float>& mask_buffer = masks_[thread];
      mask_buffer.resize(npix);
      float* mask = mask_buffer.data();
      results_[item]->resize(npix);
      float* data = results_[item]->data();
      if (tc.masked) {
        BuildMask(clipped_, win.window, std::max(kernel.cols / 2, win.taper),
                  std::max(kernel.rows / 2, win.taper), mask);
        setup.mask = mask;
        masked_[tile] = 1;
      }
      ExtractReflected(channels_[c], win.window, data);
      TaperToMean(data, win.window.height, win.window.width, win.taper);
      const WindowStats st = SolveWindow(setup, data, s);
      if (c == 0) stats_[tile] = st;
    }
  }

  // Blends the chunk's window results into `outputs`, in tile order.
  void Blend(const std::vector<int>& tiles, const std::vector<TileConstants>& constants,
             std::vector<cv::Mat>& outputs) const {
    const int ntiles = static_cast<int>(tiles.size());
#pragma omp parallel for schedule(static) if (nch_ > 1)
    for (int c = 0; c < nch_; ++c) {
      for (int i = 0; i < ntiles; ++i) {
        const int tx = tiles[i] % field_.tiles_x(), ty = tiles[i] / field_.tiles_x();
        partition_.Accumulate(tx, ty, constants[i].win, results_[i * nch_ + c]->data(), outputs[c]);
      }
    }
  }

  const std::vector<cv::Mat>& channels_;
  const cv::Mat& clipped_;
  const KernelField& field_;
  const DeconvOptions& options_;
  const SolverSettings& set_;
  const DeconvSummary& summary_;
  const Partition partition_;
  const int nch_;
  const int threads_;
  std::vector<WindowScratch> scratch_;
  std::vector<ScratchBuffer<float>> masks_;
  std::vector<WindowStats> stats_;
  std::vector<char> masked_;
  std::vector<std::unique_ptr<ScratchBuffer<float>>> results_;
};

}  // namespace

DeconvResult DeconvolveField(const cv::Mat& blurred, const KernelField& field,
                             const DeconvOptions& options) {
  options.Validate();
  Require(blurred.type() == CV_32FC1 || blurred.type() == CV_32FC3,
          "deconvolution needs a CV_32FC1 or CV_32FC3 image");
  Require(blurred.cols == field.width() && blurred.rows == field.height(),
          "kernel field size differs from the image size");
  // NaN or infinity would spread through every FFT window (and past the windows' bounds).
  Require(cv::checkRange(blurred), "deconvolution: the image holds NaN or infinite values");
  DeconvSummary summary;
  const SolverSettings set = ResolveSettings(blurred, field, options, summary);
  const cv::Mat clipped = FindClipped(blurred, options.saturation_level, summary);

  std::vector<cv::Mat> channels = SplitChannels(blurred);
  summary.luma_chroma = channels.size() == 3 && options.colour == DeconvColour::kLumaChroma;
  if (summary.luma_chroma) OpponentTransform(channels, false);
  std::vector<cv::Mat> outputs(channels.size());
  for (auto& o : outputs) o = ZerosOnAllCores(blurred.size(), CV_32F);

  TiledSolve tiled(channels, clipped, field, options, set, summary);
  tiled.Run(outputs);
  tiled.Summarize(summary);
  // The exact forward model across tiles, warm-started from the blend (eff_solve.h).
  if (UseEffModel(options.forward_model, field, summary.method)) {
    RefineOnEff(channels, clipped, field, options, set.lambda, set.hl_weight, summary, outputs);
  }
  if (summary.luma_chroma) OpponentTransform(outputs, true);
  DeconvResult result;
  result.latent = MergeChannels(outputs);
  result.summary = summary;
  return result;
}

DeconvResult Deconvolve(const cv::Mat& blurred, const cv::Mat& kernel,
                        const DeconvOptions& options) {
  // One window per channel leaves threads idle when the channels do not divide among them
  // (3 on 2 cores: the third runs alone). A large image is split into side-by-side tiles of
  // the same kernel so the windows share out evenly; the partition blends them seamlessly.
  const int threads = omp_get_max_threads(), nch = blurred.channels();
  int tiles = threads / std::gcd(threads, nch);
  if (static_cast<double>(blurred.cols) * blurred.rows / tiles < 0.5e6 ||
      blurred.cols / tiles < 4 * kernel.cols) {
    tiles = 1;
  }
  if (tiles == 1) {
    return DeconvolveField(blurred, KernelField::Uniform(blurred.cols, blurred.rows, kernel),
                           options);
  }
  return DeconvolveField(
      blurred,
      KernelField(blurred.cols, blurred.rows, tiles, 1, std::vector<cv::Mat>(tiles, kernel)),
      options);
}

}  // namespace unshake
