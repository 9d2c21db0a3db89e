// The global solve on the exact forward model across tiles (efficient filter flow,
// eff_operator.h), warm-started from the tiled result: no per-tile approximation, no seams.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "unshake/restore/deconvolve.h"
#include "unshake/restore/eff_operator.h"

namespace unshake {

struct EffSolveSettings {
  DeconvMethod method = DeconvMethod::kHl;  // hl, gauss, wiener or rl
  double regularization = 0;                // λ of the quadratic priors (gauss, wiener)
  double hl_weight = 0;                     // data weight of the hyper-Laplacian energy
  double hl_alpha = 2.0 / 3.0;
  // hl: half-quadratic steps, β rising by 2√2 to the tiled solver's final (2√2)⁷ (so 1: only
  // the final β); rl: iterations.
  int outer_steps = 8;
  // hl: start from the Gaussian-prior EFF solve (λ = `regularization`) instead of the tiles.
  bool quadratic_start = false;
  int cg_iterations = 4;  // preconditioned CG iterations per x-step (hl, gauss, wiener)
  // Fill EffSolveStats's residuals (one EFF pass each, before and after).
  bool measure_residuals = true;
};

struct EffSolveStats {
  int cg_iterations = 0;                        // in all
  double residual_start = 0, residual_end = 0;  // ‖M(Ax − y)‖ / ‖My‖ before and after
};

// Minimizes the method's energy with the data term ½‖M(Ax − y)‖² over the latent on the
// frame padded by `op.pad()` (M: `observed`, CV_8U of the frame's size, non-zero where a
// pixel is observed and unclipped), from `start` (the tiled result, frame-sized). hl: a few
// half-quadratic steps at the tiled solver's final β, each x-step
// (w AᵀMA + β∇ᵀ∇) x = w AᵀMy + β∇ᵀv by CG preconditioned with the per-tile Fourier inverse;
// gauss and wiener: the same CG on their quadratic energy; rl: x ← x·Aᵀ(My/Ax)/AᵀM1.
// All on one CV_32FC1 channel; returns the frame.
cv::Mat SolveOnEff(const EffOperator& op, const cv::Mat& blurred, const cv::Mat& observed,
                   const cv::Mat& start, const EffSolveSettings& settings,
                   EffSolveStats* stats = nullptr);

// ‖Ax − y‖ / ‖y‖ over the frame shrunk by `margin` (≥ the kernels' radius: there only the
// frame's latent matters), with `latent` frame-sized, replicated into the padding.
double EffDataResidual(const EffOperator& op, const cv::Mat& blurred, const cv::Mat& latent,
                       int margin);

// DeconvolveField's hook: refines its per-channel `outputs` (the blended tiled result) of
// `channels` on the EFF model with the latent padded by the kernels' radius, each channel with
// the method and weights its tiles ran (`lambda`, `hl_weight`); `clipped` (CV_8U, non-zero
// at clipped pixels) leaves the data term. Records what ran in `summary`.
void RefineOnEff(const std::vector<cv::Mat>& channels, const cv::Mat& clipped,
                 const KernelField& field, const DeconvOptions& options, double lambda,
                 double hl_weight, DeconvSummary& summary, std::vector<cv::Mat>& outputs);

// Whether DeconvolveField refines on the EFF model (ForwardModel::kAuto: the measured rule,
// docs/restore.md, "Exact forward model across tiles").
bool UseEffModel(ForwardModel model, const KernelField& field, DeconvMethod method);

}  // namespace unshake
