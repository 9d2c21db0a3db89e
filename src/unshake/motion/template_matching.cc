#include "unshake/motion/template_matching.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <random>
#include <sstream>

#include "unshake/util/errors.h"

namespace unshake {

void TemplateMatchOptions::Validate() const {
  Require(patch_size_px >= 8, "template matching: patch size must be at least 8 px");
  Require(candidates >= 1 && patches >= 1, "template matching: need candidates and patches");
  Require(max_shift_px >= 0 && vertical_search_px >= 0, "template matching: ranges must be >= 0");
  Require(min_ncc > -1 && min_ncc < 1, "template matching: min NCC must be in (-1, 1)");
  Require(min_peak_ratio >= 1, "template matching: min peak ratio must be >= 1");
  Require(min_texture >= 0, "template matching: min texture must be >= 0");
  Require(refine_iterations >= 1, "template matching: refine iterations must be >= 1");
}

void VelocityOptions::Validate() const {
  matching.Validate();
  Require(max_gap >= 1 && max_gap <= 8, "velocity: max gap must be in [1, 8]");
  Require(outlier_px > 0, "velocity: outlier threshold must be positive");
}

namespace {

cv::Mat Gray(const cv::Mat& image) {
  Require(!image.empty(), "template matching: empty frame");
  cv::Mat g = image;
  if (g.channels() == 3) cv::cvtColor(g, g, cv::COLOR_BGR2GRAY);
  Require(g.channels() == 1, "template matching: frames must be gray or BGR");
  cv::Mat f;
  if (g.depth() == CV_8U) {
    g.convertTo(f, CV_32F, 1.0 / 255);
  } else if (g.depth() == CV_16U) {
    g.convertTo(f, CV_32F, 1.0 / 65535);
  } else {
    g.convertTo(f, CV_32F);
  }
  return f;
}

// Vertex of the parabola through (-1, a), (0, b), (1, c), in [-0.5, 0.5].
double ParabolaPeak(double a, double b, double c) {
  const double d = a - 2 * b + c;
  if (d >= 0) return 0;
  return std::clamp(0.5 * (a - c) / d, -0.5, 0.5);
}

struct Candidate {
  cv::Point origin;
  double score;
};

// The options.patches most textured of options.candidates random P×P patches of `a`, in the
// middle of the frame and not overlapping each other much, most textured first.
std::vector<Candidate> ChooseTexturedPatches(const cv::Mat& a,
                                             const TemplateMatchOptions& options) {
  const int P = options.patch_size_px, W = a.cols, H = a.rows;
  const int r = options.vertical_search_px;
  // Texture: summed Sobel gradient magnitude over each candidate, from an integral image.
  cv::Mat gx, gy, mag, integral;
  cv::Sobel(a, gx, CV_32F, 1, 0, 3);
  cv::Sobel(a, gy, CV_32F, 0, 1, 3);
  cv::magnitude(gx, gy, mag);
  cv::integral(mag, integral, CV_64F);
  auto patch_sum = [&](cv::Point o) {
    return integral.at<double>(o.y + P, o.x + P) - integral.at<double>(o.y, o.x + P) -
           integral.at<double>(o.y + P, o.x) + integral.at<double>(o.y, o.x);
  };
  // Candidates in the middle of the frame, so content moving either way stays in view.
  const int x_lo = std::max(0, W / 5), x_hi = std::max(x_lo, W - W / 5 - P);
  const int y_lo = r + 1, y_hi = std::max(y_lo, H - P - r - 1);
  std::mt19937_64 rng(options.seed);
  std::uniform_int_distribution<int> ux(x_lo, x_hi), uy(y_lo, y_hi);
  std::vector<Candidate> candidates;
  for (int i = 0; i < options.candidates; ++i) {
    // Two statements: the order of a call's arguments is unspecified (gcc drew y first, clang
    // x, so the builds chose different patches). y first keeps the gcc builds' patches.
    const int y = uy(rng);
    const int x = ux(rng);
    const cv::Point o(x, y);
    candidates.push_back({o, patch_sum(o)});
  }
  std::sort(candidates.begin(), candidates.end(),
            [](const Candidate& p, const Candidate& q) { return p.score > q.score; });
  std::vector<Candidate> chosen;  // the most textured, not overlapping each other much
  for (const Candidate& c : candidates) {
    bool near = false;
    for (const Candidate& s : chosen) {
      near = near || (std::abs(c.origin.x - s.origin.x) < P / 2 &&
                      std::abs(c.origin.y - s.origin.y) < P / 2);
    }
    if (!near) chosen.push_back(c);
    if (static_cast<int>(chosen.size()) == options.patches) break;
  }
  return chosen;
}

// Step 1 of a patch's match: the best horizontal shift along the template's rows of frame b.
struct RowSearch {
  int dx = 0;           // px, whole
  double best_ncc = 0;  // its NCC
  double second = -1;   // the best peak away from the main lobe (ambiguity)
};

RowSearch SearchAlongRows(const cv::Mat& b, const cv::Mat& templ, cv::Point origin, int max_shift) {
  const int P = templ.cols, W = b.cols;
  const int sx0 = std::max(0, origin.x - max_shift);
  const int sx1 = std::min(W, origin.x + P + max_shift);
  cv::Mat ncc_row;
  cv::matchTemplate(b(cv::Rect(sx0, origin.y, sx1 - sx0, P)), templ, ncc_row, cv::TM_CCOEFF_NORMED);
  RowSearch found;
  cv::Point best;
  cv::minMaxLoc(ncc_row, nullptr, &found.best_ncc, nullptr, &best);
  // The best peak away from the main lobe measures ambiguity (repeated texture).
  const float* row = ncc_row.ptr<float>(0);
  for (int i = 1; i + 1 < ncc_row.cols; ++i) {
    if (std::abs(i - best.x) <= P / 4) continue;
    if (row[i] >= row[i - 1] && row[i] >= row[i + 1]) {
      found.second = std::max(found.second, double(row[i]));
    }
  }
  found.dx = sx0 + best.x - origin.x;
  return found;
}

// Steps 2 and 3: a local 2-D search around the row search's shift, its peak to sub-pixel by a
// parabola per axis, and the match's verdict (options' NCC, distinctiveness, border).
void SearchLocally(const cv::Mat& b, const cv::Mat& templ, cv::Point origin, const RowSearch& row,
                   const TemplateMatchOptions& options, PatchMatch& m) {
  const int P = templ.cols, W = b.cols, H = b.rows;
  const int r = options.vertical_search_px;
  const int lx0 = std::clamp(origin.x + row.dx - r, 0, W - P);
  const int lx1 = std::clamp(origin.x + row.dx + r + P, lx0 + P, W);
  const int ly0 = std::max(0, origin.y - r), ly1 = std::min(H, origin.y + P + r);
  cv::Mat ncc;
  cv::matchTemplate(b(cv::Rect(lx0, ly0, lx1 - lx0, ly1 - ly0)), templ, ncc, cv::TM_CCOEFF_NORMED);
  cv::Point peak;
  double peak_ncc = 0;
  cv::minMaxLoc(ncc, nullptr, &peak_ncc, nullptr, &peak);
  m.ncc = peak_ncc;
  // Distinctiveness: how much further from a perfect match the runner-up is than the best
  // (NCC values of blurred, smooth content crowd near 1, so a plain ratio of peaks cannot
  // tell them apart). Repeated texture gives ≈ 1.
  const double top = std::max(peak_ncc, row.best_ncc), eps = 0.01;
  m.peak_ratio = (1 - std::max(row.second, -1.0) + eps) / (1 - top + eps);
  // 3. Sub-pixel: a parabola through the peak and its neighbours, per axis.
  double fx = 0, fy = 0;
  if (peak.x > 0 && peak.x + 1 < ncc.cols) {
    fx = ParabolaPeak(ncc.at<float>(peak.y, peak.x - 1), ncc.at<float>(peak),
                      ncc.at<float>(peak.y, peak.x + 1));
  }
  if (peak.y > 0 && peak.y + 1 < ncc.rows) {
    fy = ParabolaPeak(ncc.at<float>(peak.y - 1, peak.x), ncc.at<float>(peak),
                      ncc.at<float>(peak.y + 1, peak.x));
  }
  m.displacement_px = {lx0 + peak.x + fx - origin.x, ly0 + peak.y + fy - origin.y};
  if (peak_ncc < options.min_ncc) {
    m.reason = "weak correlation";
  } else if (m.peak_ratio < options.min_peak_ratio) {
    m.reason = "ambiguous peak";
  } else if (peak.x == 0 || peak.x + 1 == ncc.cols || peak.y == 0 || peak.y + 1 == ncc.rows) {
    m.reason = "peak on the search border";
  } else {
    m.accepted = true;
  }
}

// Step 4: refinement by ECC alignment of the template (accurate to a few hundredths of a pixel).
void RefineByEcc(const cv::Mat& a, const cv::Mat& b, cv::Point origin,
                 const TemplateMatchOptions& options, PatchMatch& m) {
  const int P = options.patch_size_px, W = a.cols, H = a.rows;
  // A larger template than the search's, for precision: the patch grown by P/2 per side,
  // kept where it (and its match) stay inside the frames.
  const int g = P / 2;
  const int dx = static_cast<int>(std::lround(m.displacement_px.x()));
  const int dy = static_cast<int>(std::lround(m.displacement_px.y()));
  const int x0 = std::max({0, origin.x - g, -dx + 2}), y0 = std::max({0, origin.y - g, -dy + 2});
  const int x1 = std::min({W, origin.x + P + g, W - dx - 2});
  const int y1 = std::min({H, origin.y + P + g, H - dy - 2});
  if (x1 - x0 < P || y1 - y0 < P) return;
  const cv::Mat big = a(cv::Rect(x0, y0, x1 - x0, y1 - y0));
  cv::Mat warp =
      (cv::Mat_<float>(2, 3) << 1, 0, x0 + m.displacement_px.x(), 0, 1, y0 + m.displacement_px.y());
  try {
    cv::findTransformECC(big, b, warp, cv::MOTION_TRANSLATION,
                         cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS,
                                          options.refine_iterations, 1e-5),
                         cv::noArray(), 1);
    const Eigen::Vector2d refined(warp.at<float>(0, 2) - x0, warp.at<float>(1, 2) - y0);
    // Keep the refinement only where it stayed near the NCC peak.
    if ((refined - m.displacement_px).norm() < 1.5) m.displacement_px = refined;
  } catch (const cv::Exception&) {
    // ECC did not converge: keep the parabola fit.
  }
}

// One chosen patch of frame a found in frame b: texture gate, then steps 1 to 4.
PatchMatch MatchPatch(const cv::Mat& a, const cv::Mat& b, const Candidate& c, int max_shift,
                      const TemplateMatchOptions& options) {
  const int P = options.patch_size_px;
  PatchMatch m;
  m.origin_px = c.origin;
  m.texture = c.score / (static_cast<double>(P) * P);
  if (m.texture < options.min_texture) {
    m.reason = "low texture";
    return m;
  }
  const cv::Mat templ = a(cv::Rect(c.origin.x, c.origin.y, P, P));
  const RowSearch row = SearchAlongRows(b, templ, c.origin, max_shift);
  SearchLocally(b, templ, c.origin, row, options, m);
  if (m.accepted && options.refine) RefineByEcc(a, b, c.origin, options, m);
  return m;
}

// The accepted matches that agree with the most others, averaged into out's displacement;
// the accepted ones that disagree with it are rejected.
void KeepConsensus(PairDisplacement& out) {
  std::vector<const PatchMatch*> accepted;
  for (const auto& m : out.matches) {
    if (m.accepted) accepted.push_back(&m);
  }
  std::size_t best_support = 0;
  Eigen::Vector2d best_mean(0, 0);
  // Agreement: within a pixel, or 5% of the displacement (a slanted wall moves unevenly).
  auto agree = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - b).norm() < std::max(1.0, 0.05 * b.norm());
  };
  for (const PatchMatch* p : accepted) {
    Eigen::Vector2d sum(0, 0);
    std::size_t n = 0;
    for (const PatchMatch* q : accepted) {
      if (agree(q->displacement_px, p->displacement_px)) {
        sum += q->displacement_px;
        ++n;
      }
    }
    if (n > best_support) {
      best_support = n;
      best_mean = sum / n;
    }
  }
  for (auto& m : out.matches) {
    if (m.accepted && !agree(m.displacement_px, best_mean)) {
      m.accepted = false;
      m.reason = "disagrees with the other patches";
    }
  }
  out.accepted = static_cast<int>(best_support);
  out.displacement_px = best_mean;
  std::ostringstream s;
  s << out.accepted << " of " << out.matches.size() << " patches agree on (" << best_mean.x()
    << ", " << best_mean.y() << ") px";
  out.summary = s.str();
}

}  // namespace

PairDisplacement MatchFramePair(const cv::Mat& frame_a, const cv::Mat& frame_b,
                                const TemplateMatchOptions& options) {
  options.Validate();
  Require(frame_a.size() == frame_b.size(), "template matching: frames differ in size");
  const cv::Mat a = Gray(frame_a), b = Gray(frame_b);
  const int P = options.patch_size_px, W = a.cols, H = a.rows;
  const int r = options.vertical_search_px;
  Require(W >= 2 * P && H >= P + 2 * r + 2, "template matching: frames too small for the patch");
  PairDisplacement out;
  const int max_shift = options.max_shift_px > 0 ? options.max_shift_px : W;
  for (const Candidate& c : ChooseTexturedPatches(a, options)) {
    out.matches.push_back(MatchPatch(a, b, c, max_shift, options));
  }
  KeepConsensus(out);
  return out;
}

VelocityEstimate EstimateSequenceVelocity(const std::vector<cv::Mat>& frames,
                                          double frame_interval_s, const VelocityOptions& options) {
  options.Validate();
  Require(frames.size() >= 2, "velocity needs at least two frames");
  Require(std::isfinite(frame_interval_s) && frame_interval_s > 0,
          "frame interval must be positive");
  VelocityEstimate est;
  const int n = static_cast<int>(frames.size());
  for (int gap = 1; gap <= options.max_gap; ++gap) {
    for (int k = 0; k + gap < n; ++k) {
      VelocityEstimate::Pair p;
      p.first = k;
      p.second = k + gap;
      TemplateMatchOptions m = options.matching;
      m.seed = options.matching.seed + 7919 * k;  // different candidates per frame
      p.match = MatchFramePair(frames[k], frames[k + gap], m);
      est.pairs.push_back(p);
    }
  }
  // Robust constant-velocity fit: the median per-frame displacement, then least squares over
  // the pairs within the outlier threshold of it.
  std::vector<double> ux, uy;
  for (const auto& p : est.pairs) {
    if (!p.match.valid()) continue;
    const double g = p.second - p.first;
    ux.push_back(p.match.displacement_px.x() / g);
    uy.push_back(p.match.displacement_px.y() / g);
  }
  Require(!ux.empty(),
          "velocity: no frame pair could be matched (too little texture, or the "
          "motion is larger than the frame)");
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  Eigen::Vector2d u(median(ux), median(uy));
  for (int iter = 0; iter < 2; ++iter) {
    Eigen::Vector2d num(0, 0);
    double den = 0;
    est.inliers = 0;
    for (auto& p : est.pairs) {
      const double g = p.second - p.first;
      p.inlier =
          p.match.valid() && (p.match.displacement_px - g * u).norm() < options.outlier_px * g;
      if (!p.inlier) continue;
      num += g * p.match.displacement_px;
      den += g * g;
      ++est.inliers;
    }
    if (den > 0) u = num / den;
  }
  double sse = 0;
  for (const auto& p : est.pairs) {
    if (p.inlier) sse += (p.match.displacement_px - (p.second - p.first) * u).squaredNorm();
  }
  est.rms_residual_px = est.inliers > 0 ? std::sqrt(sse / est.inliers) : 0;
  est.displacement_per_frame_px = u;
  est.velocity_px_s = u / frame_interval_s;
  std::ostringstream s;
  s << "velocity (" << est.velocity_px_s.x() << ", " << est.velocity_px_s.y() << ") px/s from "
    << est.inliers << " of " << est.pairs.size() << " frame pairs, rms residual "
    << est.rms_residual_px << " px";
  est.summary = s.str();
  return est;
}

}  // namespace unshake
