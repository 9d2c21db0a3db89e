// Non-blind deconvolution, uniform or spatially variant, behind one interface.
#pragma once

#include <opencv2/core.hpp>
#include <string>

#include "unshake/kernel/kernel_field.h"
#include "unshake/util/progress.h"

namespace unshake {

enum class DeconvMethod {
  kAuto,    // chosen per input (see ChooseMethod)
  kWiener,  // Tikhonov with a gradient prior, closed form in the Fourier domain
  kGauss,   // Levin et al. 2007 Gaussian prior: first and second derivatives, closed form
  kRl,      // Richardson–Lucy, Biggs–Andrews accelerated
  kHl,      // hyper-Laplacian prior (Krishnan & Fergus 2009), half-quadratic splitting
};

DeconvMethod ParseDeconvMethod(const std::string& name);
std::string MethodName(DeconvMethod method);

// How colour images are restored.
enum class DeconvColour {
  kAuto,        // per channel (luminance/chroma measured worse, docs/restore.md)
  kPerChannel,  // each RGB channel with the chosen method
  // An orthonormal opponent transform (one luminance, two chroma channels: the noise stays
  // white and of the same σ); hl restores the luminance, the chroma, which holds little fine
  // detail, gets the closed-form Gaussian prior (measured in docs/restore.md).
  kLumaChroma,
};

// The model inverted across tiles (docs/restore.md, "Exact forward model across tiles").
enum class ForwardModel {
  kAuto,   // the measured rule (UseEffModel in eff_solve.h)
  kTiles,  // every tile's window solved on its own, blended by the partition of unity
  kEff,    // that, then refined on the exact model B = Σ_r k_r ⊛ (w_r·L) over the whole frame
};
ForwardModel ParseForwardModel(const std::string& name);
std::string ForwardModelName(ForwardModel model);

struct DeconvOptions {
  DeconvMethod method = DeconvMethod::kAuto;
  double noise_sigma = -1;     // < 0: estimated from the image
  double regularization = -1;  // < 0: chosen from the noise and the method
  // The kernels' model error, as a noise σ (linear light) the automatic regularization adds to
  // the noise's; < 0: automatic (kTiledModelErrorSigma where tiles alone restore a varying
  // field above 0.5 MP: one kernel per tile misfits data its neighbours blurred; else 0).
  double model_error_sigma = -1;
  int iterations = 0;           // 0: the method's default (rl, hl)
  double hl_alpha = 2.0 / 3.0;  // exponent of the hyper-Laplacian prior
  // Windows that reach past the frame (or hold clipped pixels) are solved with a masked data
  // term: the latent extends past the frame and only observed pixels constrain it. false:
  // reflect and taper only (the old, faster and worse model).
  bool unknown_boundary = true;
  int cg_iterations = -1;  // CG iterations of the masked solve; < 0: automatic
  // The masked solve only supplies the blurred data beyond the frame, so it runs with this
  // multiple of the (Gaussian-prior) λ: much faster convergence, measured no loss.
  double boundary_regularization_scale = 100;
  // Pixels whose brightest channel reaches this (linear) level are clipped and leave the
  // data term; > 1 disables.
  double saturation_level = 0.98;
  // hl: re-estimate the unobserved data from the latent every step (1), never (0), or
  // automatically (-1: on up to about 1 MP, where it is worth its 2 extra FFTs a step).
  int hl_refill = -1;
  DeconvColour colour = DeconvColour::kAuto;
  double chroma_regularization_scale = 30;  // λ of the chroma channels over λ (measured)
  bool rl_tv = false;                       // total-variation regularized Richardson–Lucy
  double rl_tv_weight = 0.002;
  // hl: Richardson–Lucy iterations from its result (tiles and EFF alike). Measured: one
  // gains +0.18 dB on the issue-3 set (66 cases, −0.17 … +1.25) and +0.21 dB on the end-to-end
  // gyro photos for ~7% more CPU at 1080p (docs/restore.md, "Richardson–Lucy polish").
  int hl_polish = 1;
  ForwardModel forward_model = ForwardModel::kAuto;
  int eff_iterations = -1;  // CG iterations per EFF x-step (rl: EFF iterations); < 0: automatic
  int eff_steps = -1;       // hl: half-quadratic steps of the EFF refinement; < 0: automatic
  ProgressCallback progress;

  void Validate() const;
};

struct DeconvSummary {
  DeconvMethod method = DeconvMethod::kAuto;  // the method that ran
  double noise_sigma = 0;
  double regularization = 0;
  double model_error_sigma = 0;  // what the regularization allowed for the tiles' model error
  int iterations = 0;
  int windows = 0;           // FFT windows solved
  int masked_windows = 0;    // of those, solved with the masked (unknown-boundary) data term
  int cg_iterations = 0;     // the most CG iterations any masked window ran
  double cg_residual = 0;    // the largest final relative CG residual
  int clipped_pixels = 0;    // pixels left out of the data term as clipped
  bool luma_chroma = false;  // colour restored as luminance/chroma (DeconvColour)
  ForwardModel forward_model = ForwardModel::kTiles;  // what ran: kTiles or kEff
  int eff_cg_iterations = 0;  // EFF refinement: CG iterations (rl: iterations), all channels
  std::string note;
};

struct DeconvResult {
  cv::Mat latent;  // same size and type as the input
  DeconvSummary summary;
};

// Restores a linear CV_32FC1/CV_32FC3 image blurred by `field` (B = L ⊛ k per tile, blended
// smoothly between tiles). The field must have the image's size.
DeconvResult DeconvolveField(const cv::Mat& blurred, const KernelField& field,
                             const DeconvOptions& options = {});

// The same for one kernel over the whole image.
DeconvResult Deconvolve(const cv::Mat& blurred, const cv::Mat& kernel,
                        const DeconvOptions& options = {});

// The method kAuto picks for this input and noise level (docs/restore.md: measured rule).
DeconvMethod ChooseMethod(const KernelField& field, double noise_sigma);

// The λ (quadratic priors) and hyper-Laplacian data weight chosen from the noise σ
// (linear light) and the kernel field when the options leave them automatic.
double AutoRegularization(DeconvMethod method, double noise_sigma, const KernelField& field);
double AutoHyperLaplacianWeight(double noise_sigma, const KernelField& field);

}  // namespace unshake
