#include "unshake/restore/eff_solve.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <vector>

#include "unshake/restore/window_solvers.h"
#include "unshake/util/errors.h"
#include "unshake/util/progress.h"

namespace unshake {

ForwardModel ParseForwardModel(const std::string& name) {
  if (name == "auto") return ForwardModel::kAuto;
  if (name == "tiles") return ForwardModel::kTiles;
  if (name == "eff") return ForwardModel::kEff;
  throw std::invalid_argument("unknown forward model \"" + name + "\" (auto, tiles, eff)");
}

std::string ForwardModelName(ForwardModel model) {
  switch (model) {
    case ForwardModel::kAuto:
      return "auto";
    case ForwardModel::kTiles:
      return "tiles";
    case ForwardModel::kEff:
      return "eff";
  }
  return "?";
}

namespace {

// Measured defaults (docs/restore.md, "Exact forward model across tiles").
constexpr int kEffHlSteps = 5;       // half-quadratic steps, from β = 22.6 to the final 1448
constexpr int kEffHlCg = 4;          // CG iterations per hl x-step
constexpr int kEffQuadraticCg = 10;  // CG iterations of the gauss/wiener solve
constexpr int kEffRlIterations = 10;
// ForwardModel::kAuto refines up to this many pixels (photos of about 700×700: where its
// 3.5-4× of the tiled CPU time stays a few seconds).
constexpr double kEffAutoPixels = 0.5e6;

// Element-wise passes below this size run on one thread: on a loaded machine a parallel region
// per pass costs more than it saves (the 320×240 solve of eff_test.cc: 0.4 s on one thread,
// 2-4 s on two at load average 9 with no threshold). A 0.25 MP photo's padded frame (~0.3 M
// pixels) runs on both cores: 3% less time, quiet (docs/benchmarks.md, "FFT plans"). The sums
// are per row and then in row order, so the results do not depend on it.
constexpr std::size_t kParallelPixels = 1 << 16;

// f(y) for every row y of an image like `like`, on both cores where it is large. The
// element-wise passes below run through it: OpenCV's arithmetic runs on one core.
template <class RowFunction>
void ForEachRow(const cv::Mat& like, const RowFunction& f) {
#pragma omp parallel for schedule(static) if (like.total() > kParallelPixels)
  for (int y = 0; y < like.rows; ++y) f(y);
}

// y += a·x.
void AddScaled(cv::Mat& y, float a, const cv::Mat& x) {
  ForEachRow(y, [&](int row) {
    float* py = y.ptr<float>(row);
    const float* px = x.ptr<float>(row);
    for (int c = 0; c < y.cols; ++c) py[c] += a * px[c];
  });
}

// y = x + b·y.
void ScaleAndAdd(cv::Mat& y, float b, const cv::Mat& x) {
  ForEachRow(y, [&](int row) {
    float* py = y.ptr<float>(row);
    const float* px = x.ptr<float>(row);
    for (int c = 0; c < y.cols; ++c) py[c] = px[c] + b * py[c];
  });
}

// Σ a·b, summed per row and then in row order: the same for any thread count.
double Dot(const cv::Mat& a, const cv::Mat& b) {
  std::vector<double> rows(a.rows);
  ForEachRow(a, [&](int y) {
    const float* pa = a.ptr<float>(y);
    const float* pb = b.ptr<float>(y);
    double s = 0;
    for (int x = 0; x < a.cols; ++x) s += static_cast<double>(pa[x]) * pb[x];
    rows[y] = s;
  });
  double total = 0;
  for (double r : rows) total += r;
  return total;
}

// Forward differences with no difference across the last column/row (the latent ends there),
// and their adjoints.
cv::Mat Dx(const cv::Mat& x) {
  cv::Mat g(x.size(), CV_32F);
  ForEachRow(x, [&](int y) {
    const float* s = x.ptr<float>(y);
    float* d = g.ptr<float>(y);
    for (int c = 0; c + 1 < x.cols; ++c) d[c] = s[c + 1] - s[c];
    d[x.cols - 1] = 0;
  });
  return g;
}
cv::Mat Dy(const cv::Mat& x) {
  cv::Mat g(x.size(), CV_32F);
  ForEachRow(x, [&](int y) {
    const float* s = x.ptr<float>(y);
    float* d = g.ptr<float>(y);
    if (y + 1 == x.rows) {
      std::fill(d, d + x.cols, 0.0f);
      return;
    }
    const float* s1 = x.ptr<float>(y + 1);
    for (int c = 0; c < x.cols; ++c) d[c] = s1[c] - s[c];
  });
  return g;
}
// (Dxᵀg)(c) = g(c − 1) − g(c), g zero in the last column, for row `g` of `cols`.
float DxTAt(const float* g, int c, int cols) {
  return (c > 0 ? g[c - 1] : 0.0f) - (c + 1 < cols ? g[c] : 0.0f);
}
// (Dyᵀg) from the row above (null in the first row) and this row (null in the last: g is zero
// there).
float DyTAt(const float* up, const float* g, int c) {
  return (up ? up[c] : 0.0f) - (g ? g[c] : 0.0f);
}
const float* RowAbove(const cv::Mat& g, int y) { return y > 0 ? g.ptr<float>(y - 1) : nullptr; }
const float* RowUnlessLast(const cv::Mat& g, int y) {
  return y + 1 < g.rows ? g.ptr<float>(y) : nullptr;
}
cv::Mat DxT(const cv::Mat& g) {
  cv::Mat x(g.size(), CV_32F);
  ForEachRow(g, [&](int y) {
    const float* s = g.ptr<float>(y);
    float* d = x.ptr<float>(y);
    for (int c = 0; c < g.cols; ++c) d[c] = DxTAt(s, c, g.cols);
  });
  return x;
}
cv::Mat DyT(const cv::Mat& g) {
  cv::Mat x(g.size(), CV_32F);
  ForEachRow(g, [&](int y) {
    const float* up = RowAbove(g, y);
    const float* s = RowUnlessLast(g, y);
    float* d = x.ptr<float>(y);
    for (int c = 0; c < g.cols; ++c) d[c] = DyTAt(up, s, c);
  });
  return x;
}

// The prior's normal operator: ∇ᵀ∇ x, plus the Gaussian prior's ¼ (DxxᵀDxx + DyyᵀDyy +
// 2 DxyᵀDxy) x when `curvature` (the tiled solver's PriorPower, with the same stencils).
cv::Mat PriorNormal(const cv::Mat& x, bool curvature) {
  // ∇ᵀ∇ x in one pass: Σ over the pixel's neighbours inside the latent of x(p) − x(q).
  cv::Mat out(x.size(), CV_32F);
  const int rows = x.rows, cols = x.cols;
  ForEachRow(out, [&](int y) {
    const float* up = y > 0 ? x.ptr<float>(y - 1) : nullptr;
    const float* row = x.ptr<float>(y);
    const float* down = y + 1 < rows ? x.ptr<float>(y + 1) : nullptr;
    float* o = out.ptr<float>(y);
    for (int c = 0; c < cols; ++c) {
      const float v = row[c];
      float s = 0;
      if (c > 0) s += v - row[c - 1];
      if (c + 1 < cols) s += v - row[c + 1];
      if (up) s += v - up[c];
      if (down) s += v - down[c];
      o[c] = s;
    }
  });
  if (curvature) {
    const cv::Mat gx = Dx(x), gy = Dy(x);
    const cv::Mat xx = DxT(DxT(Dx(gx))), yy = DyT(DyT(Dy(gy))), xy = DxT(DyT(Dy(gx)));
    out += 0.25f * (xx + yy + 2.0f * xy);
  }
  return out;
}

// The shrink applied to every pixel of a gradient image.
cv::Mat Shrink(const ShrinkTable& shrink, const cv::Mat& g) {
  cv::Mat out(g.size(), CV_32F);
  ForEachRow(g, [&](int y) { shrink.Apply(g.ptr<float>(y), out.ptr<float>(y), g.cols); });
  return out;
}

// data + β·(Dxᵀgx + Dyᵀgy) in one pass: the hl x-step's right-hand side (the adjoints as DxT
// and DyT above).
cv::Mat DataPlusDivergence(const cv::Mat& data, float beta, const cv::Mat& gx, const cv::Mat& gy) {
  cv::Mat out(data.size(), CV_32F);
  ForEachRow(out, [&](int y) {
    const float* sx = gx.ptr<float>(y);
    const float* up = RowAbove(gy, y);
    const float* sy = RowUnlessLast(gy, y);
    const float* d = data.ptr<float>(y);
    float* o = out.ptr<float>(y);
    for (int c = 0; c < out.cols; ++c) {
      o[c] = d[c] + beta * (DxTAt(sx, c, out.cols) + DyTAt(up, sy, c));
    }
  });
  return out;
}

struct Problem {
  const EffOperator& op;
  cv::Mat mask;  // CV_32F, frame
  double data_weight, prior_weight;
  bool curvature;
  EffInverseWeights inverse() const {
    return {data_weight, prior_weight, curvature ? 0.25 * prior_weight : 0.0};
  }
  // AᵀMA x: the data part of the normal operator (2 EFF passes).
  cv::Mat DataNormal(const cv::Mat& x) const {
    cv::Mat ax = op.Apply(x);
    ForEachRow(ax, [&](int y) {
      float* a = ax.ptr<float>(y);
      const float* m = mask.ptr<float>(y);
      for (int c = 0; c < ax.cols; ++c) a[c] *= m[c];
    });
    return op.ApplyAdjoint(ax);
  }
  // data_weight · `data_normal` + prior_weight · the prior's normal operator of x.
  cv::Mat Combine(const cv::Mat& data_normal, const cv::Mat& x) const {
    cv::Mat out = PriorNormal(x, curvature);
    const float dw = static_cast<float>(data_weight), pw = static_cast<float>(prior_weight);
    ForEachRow(out, [&](int y) {
      float* o = out.ptr<float>(y);
      const float* dn = data_normal.ptr<float>(y);
      for (int c = 0; c < out.cols; ++c) o[c] = pw * o[c] + dw * dn[c];
    });
    return out;
  }
};

// Preconditioned CG on Normal(x) = rhs from x, `iterations` steps. `data_normal` is AᵀMA x,
// kept up to date as x moves (so a continuation that changes only the prior's weight and the
// right-hand side needs no EFF pass to restart); empty: computed here.
int Pcg(const Problem& p, const cv::Mat& rhs, cv::Mat& x, int iterations, cv::Mat& data_normal) {
  if (data_normal.empty()) data_normal = p.DataNormal(x);
  cv::Mat r = p.Combine(data_normal, x);
  ScaleAndAdd(r, -1.0f, rhs);  // rhs − Normal(x)
  cv::Mat z = p.op.ApplyInverse(r, p.inverse());
  cv::Mat d = z.clone();
  double rz = Dot(r, z);
  int it = 0;
  for (; it < iterations && rz > 0; ++it) {
    const cv::Mat qd = p.DataNormal(d);
    const cv::Mat q = p.Combine(qd, d);
    const double dq = Dot(d, q);
    if (!(dq > 0)) break;
    const float a = static_cast<float>(rz / dq);
    AddScaled(x, a, d);
    AddScaled(data_normal, a, qd);
    AddScaled(r, -a, q);
    z = p.op.ApplyInverse(r, p.inverse());
    const double rz_new = Dot(r, z);
    ScaleAndAdd(d, static_cast<float>(rz_new / rz), z);
    rz = rz_new;
  }
  return it;
}

double MaskedResidual(const EffOperator& op, const cv::Mat& y, const cv::Mat& mask,
                      const cv::Mat& x) {
  const cv::Mat e = (op.Apply(x) - y).mul(mask);
  const cv::Mat my = y.mul(mask);
  const double den = Dot(my, my);
  return den > 0 ? std::sqrt(Dot(e, e) / den) : 0;
}

}  // namespace

cv::Mat SolveOnEff(const EffOperator& op, const cv::Mat& blurred, const cv::Mat& observed,
                   const cv::Mat& start, const EffSolveSettings& s, EffSolveStats* stats) {
  Require(blurred.type() == CV_32FC1 && blurred.size() == op.blurred_size(),
          "EFF solve: the blurred channel must be CV_32FC1 of the frame's size");
  Require(start.type() == CV_32FC1 && start.size() == op.blurred_size(),
          "EFF solve: the start must be CV_32FC1 of the frame's size");
  Require(observed.type() == CV_8UC1 && observed.size() == op.blurred_size(),
          "EFF solve: the observed mask must be CV_8UC1 of the frame's size");
  Require(s.outer_steps >= 0 && s.cg_iterations >= 0, "EFF solve: negative iteration count");
  const cv::Size pad = op.pad();
  cv::Mat x;
  cv::copyMakeBorder(start, x, pad.height, pad.height, pad.width, pad.width, cv::BORDER_REPLICATE);
  cv::Mat mask;
  observed.convertTo(mask, CV_32F);
  cv::threshold(mask, mask, 0, 1, cv::THRESH_BINARY);
  const cv::Mat my = blurred.mul(mask);
  EffSolveStats st;
  if (s.measure_residuals) st.residual_start = MaskedResidual(op, blurred, mask, x);
  switch (s.method) {
    case DeconvMethod::kHl: {
      Require(s.hl_weight > 0, "EFF solve: hl needs a positive data weight");
      if (s.quadratic_start) {
        Require(s.regularization > 0, "EFF solve: the Gaussian start needs a positive λ");
        const Problem q{op, mask, 1.0, s.regularization, true};
        cv::Mat data_normal;
        st.cg_iterations += Pcg(q, op.ApplyAdjoint(my), x, s.cg_iterations, data_normal);
      }
      // The schedule ends at the tiled solver's last β, (2√2)⁷.
      const cv::Mat data_rhs = s.hl_weight * op.ApplyAdjoint(my);
      cv::Mat data_normal;  // AᵀMA x, carried from step to step
      for (int step = 0; step < s.outer_steps; ++step) {
        const double beta = HlBeta(step, s.outer_steps);
        const Problem p{op, mask, s.hl_weight, beta, false};
        const ShrinkTable& shrink = ShrinkTable::Get(s.hl_alpha, beta);
        const cv::Mat rhs = DataPlusDivergence(data_rhs, static_cast<float>(beta),
                                               Shrink(shrink, Dx(x)), Shrink(shrink, Dy(x)));
        st.cg_iterations += Pcg(p, rhs, x, s.cg_iterations, data_normal);
      }
      break;
    }
    case DeconvMethod::kGauss:
    case DeconvMethod::kWiener: {
      Require(s.regularization > 0, "EFF solve: the quadratic priors need a positive λ");
      const Problem p{op, mask, 1.0, s.regularization, s.method == DeconvMethod::kGauss};
      cv::Mat data_normal;
      st.cg_iterations += Pcg(p, op.ApplyAdjoint(my), x, s.cg_iterations, data_normal);
      break;
    }
    case DeconvMethod::kRl: {
      // x ← x · Aᵀ(My / Ax) / AᵀM1; where no observed pixel sees x (AᵀM1 ≈ 0) it stays.
      const cv::Mat norm = op.ApplyAdjoint(mask);
      x = cv::max(x, 1e-4f);
      for (int it = 0; it < s.outer_steps; ++it) {
        cv::Mat ratio = op.Apply(x);  // → My / Ax
        ForEachRow(ratio, [&](int y) {
          float* r = ratio.ptr<float>(y);
          const float* m = my.ptr<float>(y);
          for (int c = 0; c < ratio.cols; ++c) r[c] = m[c] / std::max(r[c], 1e-6f);
        });
        const cv::Mat up = op.ApplyAdjoint(ratio);
        ForEachRow(x, [&](int y) {
          float* px = x.ptr<float>(y);
          const float* pu = up.ptr<float>(y);
          const float* pn = norm.ptr<float>(y);
          for (int c = 0; c < x.cols; ++c) {
            if (pn[c] > 1e-3f) px[c] *= std::max(pu[c], 0.0f) / pn[c];
          }
        });
      }
      break;
    }
    default:
      throw std::invalid_argument("EFF solve: no solver for method " + MethodName(s.method));
  }
  if (s.measure_residuals) st.residual_end = MaskedResidual(op, blurred, mask, x);
  if (stats != nullptr) *stats = st;
  return x(cv::Rect(pad.width, pad.height, blurred.cols, blurred.rows)).clone();
}

double EffDataResidual(const EffOperator& op, const cv::Mat& blurred, const cv::Mat& latent,
                       int margin) {
  Require(latent.type() == CV_32FC1 && latent.size() == op.blurred_size(),
          "EFF residual: the latent must be CV_32FC1 of the frame's size");
  const cv::Size pad = op.pad();
  cv::Mat x;
  cv::copyMakeBorder(latent, x, pad.height, pad.height, pad.width, pad.width, cv::BORDER_REPLICATE);
  const cv::Rect inner(margin, margin, blurred.cols - 2 * margin, blurred.rows - 2 * margin);
  Require(inner.width > 0 && inner.height > 0, "EFF residual: margin larger than the frame");
  const cv::Mat e = op.Apply(x)(inner) - blurred(inner);
  const cv::Mat y = blurred(inner).clone(), ec = e.clone();
  return std::sqrt(Dot(ec, ec) / Dot(y, y));
}

namespace {
// The settings the refinement of channel `c` runs with.
EffSolveSettings ChannelSettings(const DeconvOptions& options, const DeconvSummary& summary,
                                 std::size_t c, double lambda, double hl_weight) {
  EffSolveSettings s;
  // As the tiles: luminance/chroma restores the chroma with the Gaussian prior.
  const bool chroma = summary.luma_chroma && c > 0;
  s.method =
      chroma && summary.method != DeconvMethod::kWiener ? DeconvMethod::kGauss : summary.method;
  s.regularization = lambda * (chroma ? options.chroma_regularization_scale : 1.0);
  s.hl_weight = hl_weight;
  s.hl_alpha = options.hl_alpha;
  const bool rl = s.method == DeconvMethod::kRl;
  s.outer_steps = rl ? kEffRlIterations : kEffHlSteps;
  if (!rl && options.eff_steps >= 0) s.outer_steps = options.eff_steps;
  s.cg_iterations = s.method == DeconvMethod::kHl ? kEffHlCg : kEffQuadraticCg;
  if (options.eff_iterations >= 0) {
    (rl ? s.outer_steps : s.cg_iterations) = options.eff_iterations;
  }
  s.measure_residuals = false;  // only the iteration count is reported
  return s;
}

// The refinement of one channel from `start`, with the hl polish after it; adds its CG
// iterations to `summary`.
cv::Mat RefineChannel(const EffOperator& op, const cv::Mat& blurred, const cv::Mat& observed,
                      const cv::Mat& start, const EffSolveSettings& s, int polish_iterations,
                      DeconvSummary& summary) {
  EffSolveStats st;
  cv::Mat out = SolveOnEff(op, blurred, observed, start, s, &st);
  summary.eff_cg_iterations += s.method == DeconvMethod::kRl ? s.outer_steps : st.cg_iterations;
  if (s.method == DeconvMethod::kHl && polish_iterations > 0) {  // as the tiles do
    EffSolveSettings polish = s;
    polish.method = DeconvMethod::kRl;
    polish.outer_steps = polish_iterations;
    out = SolveOnEff(op, blurred, observed, out, polish);
  }
  return out;
}
}  // namespace

void RefineOnEff(const std::vector<cv::Mat>& channels, const cv::Mat& clipped,
                 const KernelField& field, const DeconvOptions& options, double lambda,
                 double hl_weight, DeconvSummary& summary, std::vector<cv::Mat>& outputs) {
  const EffOperator op(field, {field.MaxRadiusX(), field.MaxRadiusY()});
  const cv::Mat observed = clipped == 0;
  for (std::size_t c = 0; c < channels.size(); ++c) {
    outputs[c] = RefineChannel(op, channels[c], observed, outputs[c],
                               ChannelSettings(options, summary, c, lambda, hl_weight),
                               options.hl_polish, summary);
    ReportProgress(options.progress, "exact model", static_cast<double>(c + 1) / channels.size());
  }
  summary.forward_model = ForwardModel::kEff;
}

bool UseEffModel(ForwardModel model, const KernelField& field, DeconvMethod method) {
  if (model == ForwardModel::kTiles) return false;
  if (model == ForwardModel::kEff) return true;
  // Measured (hl): +0.3 to +0.75 dB on simulated strong roll, +0.8 to +3.9 dB on 5 of the 7
  // end-to-end gyro cases (the others ±0.1), for 3.5-5× the tiled CPU time: only where that
  // time is small. One kernel everywhere is restored exactly by the tiles.
  if (static_cast<double>(field.width()) * field.height() > kEffAutoPixels) return false;
  return method == DeconvMethod::kHl && !field.IsUniform();
}

}  // namespace unshake
