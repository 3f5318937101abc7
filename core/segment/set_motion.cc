#include "core/segment/set_motion.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "core/common/rng.h"
#include "core/segment/mask_ops.h"
#include "core/segment/temporal.h"

namespace swan::segment {
namespace {

// Fewer fitted samples than this give no cue.
constexpr int kMinSamples = 24;
// The nearest set's parallax: this quantile of the fitted samples', times the margin.
constexpr double kNearQuantile = 0.98;
constexpr double kNearMargin = 1.25;
// Step (px) of the displacements tried along the set's motion.
constexpr double kAliasStepPx = 0.5;
// RANSAC scores its candidates on about this many samples.
constexpr std::size_t kRansacScoreSamples = 600;

struct Sample {
  cv::Vec2d p;     // normalised position
  cv::Vec2d flow;  // px
  cv::Vec3d line;  // the flow's line through p, normalised so that its (a, b) is a unit vector
  bool band = false;
};

// g(p): the direction in which the set moves at normalised position p for the epipole e (up to
// the sign of e): away from a finite epipole, along -e's direction for one at infinity.
cv::Vec2d Direction(const cv::Vec3d& e, const cv::Vec2d& p) {
  return cv::Vec2d(e[2] * p[0] - e[0], e[2] * p[1] - e[1]);
}

// Perpendicular distance (px) of `flow` from the epipolar direction g, and its parallax along g.
void Decompose(const cv::Vec2d& g, const cv::Vec2d& flow, double& residual, double& parallax) {
  const double g2 = g.dot(g);
  if (g2 < 1e-18) {
    residual = std::hypot(flow[0], flow[1]);
    parallax = 0.0;
    return;
  }
  residual = std::abs(flow[0] * g[1] - flow[1] * g[0]) / std::sqrt(g2);
  parallax = flow.dot(g) / g2;
}

bool Fits(const Sample& s, const cv::Vec3d& e, const SetMotionParams& params) {
  double residual = 0.0;
  double parallax = 0.0;
  Decompose(Direction(e, s.p), s.flow, residual, parallax);
  const double flow = std::hypot(s.flow[0], s.flow[1]);
  return parallax > 0.0 && residual <= params.residual_px + params.residual_flow_fraction * flow;
}

int CountFits(const std::vector<Sample>& samples, const cv::Vec3d& e,
              const SetMotionParams& params) {
  int n = 0;
  for (const Sample& s : samples) n += Fits(s, e, params) ? 1 : 0;
  return n;
}

// Least squares on the fitting samples: the e minimising sum (line . e)^2, |e| = 1, its sign
// chosen so that parallax is positive.
cv::Vec3d Refine(const std::vector<Sample>& samples, const cv::Vec3d& e,
                 const SetMotionParams& params) {
  cv::Matx33d scatter = cv::Matx33d::zeros();
  int n = 0;
  for (const Sample& s : samples) {
    if (!Fits(s, e, params)) continue;
    scatter += s.line * s.line.t();
    ++n;
  }
  if (n < 3) return e;
  cv::Mat values;
  cv::Mat vectors;
  cv::eigen(cv::Mat(scatter), values, vectors);
  cv::Vec3d refined(vectors.at<double>(2, 0), vectors.at<double>(2, 1), vectors.at<double>(2, 2));
  if (CountFits(samples, -refined, params) > CountFits(samples, refined, params)) {
    refined = -refined;
  }
  return CountFits(samples, refined, params) >= CountFits(samples, e, params) ? refined : e;
}

double Quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(
      std::clamp(q, 0.0, 1.0) * static_cast<double>(values.size() - 1) + 0.5);
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

// Whether a pixel's flow, which says it is the subject, may be one period off on a periodic
// texture (a brick wall): some displacement the still set could have there (along g, at a
// parallax from `low_parallax` to `high_parallax`) carries the pixel's grey levels about as well as
// the measured flow does, while a displacement 1 px off the measured flow does not (the patch is
// structured enough to tell).
class AliasTest {
 public:
  AliasTest(const cv::Mat& gray, const cv::Mat& other_gray, double low_parallax,
            double high_parallax, const SetMotionParams& params)
      : low_(std::max(0.0, low_parallax)),
        high_(high_parallax),
        margin_(static_cast<float>(params.alias_margin)),
        min_contrast_(static_cast<float>(params.alias_min_contrast)) {
    assert(gray.rows >= 2 && gray.cols >= 2 && other_gray.size() == gray.size());
    gray.convertTo(gray_, CV_32F);
    other_gray.convertTo(other_, CV_32F);
    enabled_ = params.alias_margin >= 0.0 && high_ > low_;
  }

  [[nodiscard]] bool SetExplains(int c, int r, const cv::Vec2d& g, const cv::Vec2d& flow) const {
    const double g_length = std::sqrt(g.dot(g));
    if (!enabled_ || g_length < 1e-12) return false;
    const cv::Vec2d unit = g / g_length;
    const float at_flow = PatchError(c, r, flow);
    const float contrast =
        0.5F * (PatchError(c, r, flow + unit) + PatchError(c, r, flow - unit)) - at_flow;
    if (contrast < min_contrast_) return false;
    const float bar = at_flow + margin_ * contrast;
    const double step = kAliasStepPx / g_length;
    for (double s = low_; s <= high_; s += step) {
      if (PatchError(c, r, s * g) <= bar) return true;
    }
    return false;
  }

 private:
  // Mean absolute grey difference of the 3x3 patch at (c, r) and the other frame's displaced by
  // `d` (bilinear, clamped at the frame's edges).
  [[nodiscard]] float PatchError(int c, int r, const cv::Vec2d& d) const {
    const int w = gray_.cols;
    const int h = gray_.rows;
    float sum = 0.0F;
    for (int dr = -1; dr <= 1; ++dr) {
      const int y = std::clamp(r + dr, 0, h - 1);
      const float* row = gray_.ptr<float>(y);
      const float sy = std::clamp(static_cast<float>(y + d[1]), 0.0F, h - 1.001F);
      const int y0 = static_cast<int>(sy);
      const float fy = sy - static_cast<float>(y0);
      const float* a = other_.ptr<float>(y0);
      const float* b = other_.ptr<float>(y0 + 1);
      for (int dc = -1; dc <= 1; ++dc) {
        const int x = std::clamp(c + dc, 0, w - 1);
        const float sx = std::clamp(static_cast<float>(x + d[0]), 0.0F, w - 1.001F);
        const int x0 = static_cast<int>(sx);
        const float fx = sx - static_cast<float>(x0);
        const float top = (1.0F - fx) * a[x0] + fx * a[x0 + 1];
        const float bottom = (1.0F - fx) * b[x0] + fx * b[x0 + 1];
        sum += std::abs(row[x] - ((1.0F - fy) * top + fy * bottom));
      }
    }
    return sum / 9.0F;
  }

  cv::Mat gray_;
  cv::Mat other_;
  double low_;
  double high_;
  float margin_;
  float min_contrast_;
  bool enabled_ = false;
};

// `box` grown by `reach` of its width and height on each side.
cv::Rect GrownBox(const cv::Rect& box, double reach) {
  const int gx = static_cast<int>(std::lround(reach * box.width));
  const int gy = static_cast<int>(std::lround(reach * box.height));
  return {box.x - gx, box.y - gy, box.width + 2 * gx, box.height + 2 * gy};
}

// The bounding box of component `i` in `connectedComponentsWithStats`'s `stats`.
cv::Rect ComponentBox(const cv::Mat& stats, int i) {
  return {stats.at<int>(i, cv::CC_STAT_LEFT), stats.at<int>(i, cv::CC_STAT_TOP),
          stats.at<int>(i, cv::CC_STAT_WIDTH), stats.at<int>(i, cv::CC_STAT_HEIGHT)};
}

}  // namespace

SetTexture MeasureSetTexture(const cv::Mat& gray, const SetMotionParams& params) {
  assert(gray.type() == CV_8UC1);
  SetTexture out;
  // The structure tensor: 3x3 means of the products of the per-pixel luma differences (Sobel / 8).
  cv::Mat gx;
  cv::Mat gy;
  cv::Sobel(gray, gx, CV_32F, 1, 0, 3, 1.0 / 8.0);
  cv::Sobel(gray, gy, CV_32F, 0, 1, 3, 1.0 / 8.0);
  std::vector<cv::Mat> products = {gx.mul(gx), gx.mul(gy), gy.mul(gy)};
  for (cv::Mat& p : products) cv::blur(p, p, cv::Size(3, 3));
  cv::merge(products, out.tensor);
  // Textured: the tensor's smaller eigenvalue is strong (flow measurable in both components; a
  // stripe only gives the flow across it).
  out.textured = cv::Mat::zeros(gray.size(), CV_8UC1);
  const auto strength = static_cast<float>(params.texture_strength);
  for (int r = 0; r < gray.rows; ++r) {
    const auto* st = out.tensor.ptr<cv::Vec3f>(r);
    auto* t = out.textured.ptr<std::uint8_t>(r);
    for (int c = 0; c < gray.cols; ++c) {
      const float half_trace = 0.5F * (st[c][0] + st[c][2]);
      const float half_diff = 0.5F * (st[c][0] - st[c][2]);
      const float min_eigen = half_trace - std::sqrt(half_diff * half_diff + st[c][1] * st[c][1]);
      t[c] = min_eigen >= strength ? 255 : 0;
    }
  }
  cv::rectangle(out.textured, cv::Rect(0, 0, gray.cols, gray.rows), cv::Scalar(0));
  const cv::Mat band = OuterBand(gray.size());
  out.band_fraction = static_cast<double>(cv::countNonZero(out.textured & band)) /
                      std::max(1, cv::countNonZero(band));
  return out;
}

SetMotion AnalyseSetMotion(const cv::Mat& gray, const cv::Mat& other_gray,
                           const SetTexture& texture, const cv::Mat& flow,
                           const SetMotionParams& params) {
  assert(flow.type() == CV_32FC2 && texture.textured.size() == flow.size());
  assert(gray.size() == flow.size() && other_gray.size() == flow.size());
  SetMotion out;
  const cv::Size size = flow.size();
  const cv::Mat& textured = texture.textured;
  const cv::Mat& tensor = texture.tensor;
  out.foreground_probability = cv::Mat(size, CV_32FC1, cv::Scalar(0.5F));
  out.moves_like_set = cv::Mat::zeros(size, CV_8UC1);
  out.judged = cv::Mat::zeros(size, CV_8UC1);
  if (!texture.Enough(params)) {
    out.reason = "too little of the set is textured";
    return out;
  }
  const double w = size.width;
  const auto normalised = [&](int c, int r) {
    return cv::Vec2d((c + 0.5 - 0.5 * w) / w, (r + 0.5 - 0.5 * size.height) / w);
  };
  const cv::Rect inner = FrameMiddle(size);

  std::vector<Sample> samples;
  std::size_t still_band = 0;  // textured outer-band grid points that barely move
  const int step = std::max(1, params.sample_step_px);
  for (int r = step / 2; r < size.height; r += step) {
    const auto* t = textured.ptr<std::uint8_t>(r);
    const auto* f = flow.ptr<cv::Vec2f>(r);
    for (int c = step / 2; c < size.width; c += step) {
      if (t[c] == 0) continue;
      const bool band = !inner.contains(cv::Point(c, r));
      const cv::Vec2d v(f[c][0], f[c][1]);
      const double length = std::hypot(v[0], v[1]);
      if (length < params.min_sample_flow_px) {
        if (band) ++still_band;
        continue;
      }
      Sample s;
      s.p = normalised(c, r);
      s.flow = v;
      // The line through p along the flow: normal (-v_y, v_x) / |v|.
      const cv::Vec2d normal(-v[1] / length, v[0] / length);
      s.line = cv::Vec3d(normal[0], normal[1], -normal.dot(s.p));
      s.band = band;
      samples.push_back(s);
    }
  }
  if (static_cast<int>(samples.size()) < kMinSamples) {
    out.reason = "the set barely moves";
    return out;
  }

  // RANSAC: two flow lines meet at a candidate epipole, scored on an even subset of the samples
  // (the fit then refined and judged on all of them).
  std::vector<Sample> subset;
  const std::size_t stride = std::max<std::size_t>(1, samples.size() / kRansacScoreSamples);
  for (std::size_t i = 0; i < samples.size(); i += stride) subset.push_back(samples[i]);
  Rng rng(params.seed);
  cv::Vec3d best(0.0, 0.0, 0.0);
  int best_count = -1;
  for (int i = 0; i < params.ransac_iterations; ++i) {
    const Sample& a = samples[rng.UniformInt(samples.size())];
    const Sample& b = samples[rng.UniformInt(samples.size())];
    cv::Vec3d e = a.line.cross(b.line);
    const double norm = cv::norm(e);
    if (norm < 1e-12) continue;
    e /= norm;
    for (const cv::Vec3d& candidate : {e, cv::Vec3d(-e)}) {
      const int count = CountFits(subset, candidate, params);
      if (count > best_count) {
        best_count = count;
        best = candidate;
      }
    }
  }
  best = Refine(samples, best, params);
  std::vector<double> set_flow;
  std::vector<double> band_parallax;
  std::vector<double> set_parallax;
  for (const Sample& s : samples) {
    if (!Fits(s, best, params)) continue;
    set_flow.push_back(std::hypot(s.flow[0], s.flow[1]));
    double residual = 0.0;
    double parallax = 0.0;
    Decompose(Direction(best, s.p), s.flow, residual, parallax);
    set_parallax.push_back(parallax);
    if (s.band) band_parallax.push_back(parallax);
  }
  // Textured outer-band pixels that barely move are the farthest set when the camera moves
  // (a textured sky at infinity): their parallax counts as none.
  band_parallax.insert(band_parallax.end(), still_band, 0.0);
  out.epipole = best;
  out.inlier_fraction = static_cast<double>(set_flow.size()) / samples.size();
  out.median_set_flow_px = Quantile(set_flow, 0.5);
  out.far_parallax = Quantile(band_parallax, params.far_quantile);
  if (out.inlier_fraction < params.min_inlier_fraction) {
    out.reason = "the set does not move as under a camera that translates without turning";
    return out;
  }
  if (out.median_set_flow_px < params.min_set_flow_px ||
      static_cast<int>(band_parallax.size()) < kMinSamples) {
    out.reason = "the set barely moves";
    return out;
  }
  out.usable = true;

  // Where the flow carries the frame's colour to the other frame.
  const cv::Mat error = PhotometricError(gray, other_gray, flow);

  // Every pixel judged (untextured ones with less weight).
  const bool far_at_infinity = out.far_parallax < params.min_sample_flow_px;
  const double low = params.subject_parallax_fraction * out.far_parallax;
  const double high = params.set_parallax_fraction * out.far_parallax;
  const auto p_subject = static_cast<float>(params.evidence_probability);
  // The nearest set's parallax: a high quantile of the fitted samples', with a margin.
  const AliasTest alias{gray, other_gray, high, Quantile(set_parallax, kNearQuantile) * kNearMargin,
                        params};
  cv::Mat flat_subject = cv::Mat::zeros(size, CV_8UC1);
  for (int r = 0; r < size.height; ++r) {
    const auto* t = textured.ptr<std::uint8_t>(r);
    const float* err = error.ptr<float>(r);
    const auto* st_row = tensor.ptr<cv::Vec3f>(r);
    const auto* f = flow.ptr<cv::Vec2f>(r);
    float* prob = out.foreground_probability.ptr<float>(r);
    auto* like_set = out.moves_like_set.ptr<std::uint8_t>(r);
    auto* judged = out.judged.ptr<std::uint8_t>(r);
    auto* flat_subject_row = flat_subject.ptr<std::uint8_t>(r);
    for (int c = 0; c < size.width; ++c) {
      // A flow error of a fraction of a pixel costs more grey levels the stronger the texture.
      const cv::Vec3f& st = st_row[c];
      if (err[c] > params.max_photometric_error +
                       params.photometric_flow_tolerance_px * std::sqrt(st[0] + st[2])) {
        continue;
      }
      const cv::Vec2d v(f[c][0], f[c][1]);
      const cv::Vec2d g = Direction(best, normalised(c, r));
      double residual = 0.0;
      double parallax = 0.0;
      Decompose(g, v, residual, parallax);
      // How well the flow is measured: in both directions (textured), only along the set's
      // motion g (an edge across it: the parallax is measured, the residual is not), or not at
      // all but interpolated from around (a flat area); an edge along g says nothing.
      const bool measured = t[c] != 0;
      const double g2 = g.dot(g);
      const double along_g =
          g2 > 0.0 ? (st[0] * g[0] * g[0] + 2.0 * st[1] * g[0] * g[1] + st[2] * g[1] * g[1]) / g2
                   : 0.0;
      const bool measured_along_g = measured || along_g >= params.texture_strength;
      const bool flat = st[0] + st[2] < params.texture_strength;
      if (!measured_along_g && (!flat || params.untextured_evidence_probability <= 0.5)) continue;
      const double length = std::hypot(v[0], v[1]);
      double subject = 0.0;  // 0: moves like the set, 1: like the subject
      if (measured &&
          residual > 2.0 * (params.residual_px + params.residual_flow_fraction * length)) {
        subject = 1.0;
      } else if (far_at_infinity) {
        // Keeping up with the camera is what the sky does too: no evidence either way.
        if (length < params.min_sample_flow_px) continue;
      } else if (parallax <= low) {
        subject = 1.0;
      } else if (parallax < high) {
        subject = (high - parallax) / (high - low);
      }
      // Subject evidence that the still set explains as well is none (a periodic texture).
      if (subject > 0.0 && measured_along_g && alias.SetExplains(c, r, g, v)) continue;
      judged[c] = 1;
      if (subject == 0.0) like_set[c] = 1;
      const double p = measured_along_g ? p_subject : params.untextured_evidence_probability;
      const double q = measured_along_g ? params.set_evidence_probability
                                        : 0.5 - (params.untextured_evidence_probability - 0.5) *
                                                    (0.5 - params.set_evidence_probability) /
                                                    (params.evidence_probability - 0.5);
      prob[c] = static_cast<float>(subject * p + (1.0 - subject) * q);
      if (!measured_along_g && subject > 0.5) flat_subject_row[c] = 255;
    }
  }
  // A flat area keeping up with the camera that reaches the frame's edge is more likely what lies
  // beyond the set (a plain sky at infinity keeps up with any camera) than the framed subject:
  // no evidence there.
  const cv::Mat beyond = ComponentsReachingEdges(flat_subject, FrameEdges::kAny);
  out.foreground_probability.setTo(0.5F, beyond);
  out.judged.setTo(0, beyond);
  return out;
}

SetMotion CombineSetMotions(const SetMotion& behind, const SetMotion& ahead) {
  if (!ahead.usable) return behind;
  if (!behind.usable) return ahead;
  assert(behind.foreground_probability.size() == ahead.foreground_probability.size());
  SetMotion out = behind;
  out.median_set_flow_px = 0.5 * (behind.median_set_flow_px + ahead.median_set_flow_px);
  out.foreground_probability = cv::Mat(behind.foreground_probability.size(), CV_32FC1);
  for (int r = 0; r < out.foreground_probability.rows; ++r) {
    const float* a = behind.foreground_probability.ptr<float>(r);
    const float* b = ahead.foreground_probability.ptr<float>(r);
    float* o = out.foreground_probability.ptr<float>(r);
    for (int c = 0; c < out.foreground_probability.cols; ++c) {
      o[c] = 1.0F / (1.0F + std::exp(-0.5F * (ClampedLogit(a[c]) + ClampedLogit(b[c]))));
    }
  }
  out.moves_like_set = behind.moves_like_set & ahead.moves_like_set;
  out.judged = behind.judged | ahead.judged;
  return out;
}

cv::Mat RemoveSetComponents(const cv::Mat& mask, const SetMotion& motion, const cv::Mat& predicted,
                            double fraction, int min_judged) {
  if (!motion.usable || motion.judged.size() != mask.size()) return mask;
  return DropComponentsByShare(mask, motion.moves_like_set, motion.judged, fraction, min_judged,
                               predicted);
}

cv::Mat KeepSubjectMotionComponents(const cv::Mat& mask, const SetMotion& motion,
                                    double min_share) {
  if (!motion.usable || motion.judged.size() != mask.size()) return mask;
  // Marked: the pixels without subject evidence; a component is dropped when they are all but
  // `min_share` of it.
  const cv::Mat subject = (motion.judged != 0) & (motion.foreground_probability > 0.5F);
  cv::Mat marked;
  cv::bitwise_not(subject, marked);
  marked &= 1;
  return DropComponentsByShare(mask, marked, cv::Mat(), 1.0 - min_share);
}

cv::Mat AdmitSubjectMotionComponents(const cv::Mat& candidates, const cv::Mat& selected,
                                     const SetMotion& motion, int min_px, double min_share,
                                     double reach) {
  assert(candidates.type() == CV_8UC1 && selected.type() == CV_8UC1);
  assert(selected.size() == candidates.size());
  if (!motion.usable || motion.judged.size() != candidates.size() ||
      cv::countNonZero(selected) == 0) {
    return cv::Mat::zeros(candidates.size(), CV_8UC1);
  }
  const cv::Rect near = GrownBox(cv::boundingRect(selected), reach);
  cv::Mat labels;
  cv::Mat stats;
  cv::Mat centroids;
  const int n = cv::connectedComponentsWithStats(candidates, labels, stats, centroids, 8, CV_32S);
  std::vector<int> subject(static_cast<std::size_t>(n), 0);
  std::vector<int> on_selected(static_cast<std::size_t>(n), 0);
  for (int r = 0; r < labels.rows; ++r) {
    const int* l = labels.ptr<int>(r);
    const float* p = motion.foreground_probability.ptr<float>(r);
    const auto* j = motion.judged.ptr<std::uint8_t>(r);
    const auto* s = selected.ptr<std::uint8_t>(r);
    for (int c = 0; c < labels.cols; ++c) {
      if (l[c] == 0) continue;
      const auto k = static_cast<std::size_t>(l[c]);
      if (j[c] != 0 && p[c] > 0.5F) ++subject[k];
      if (s[c] != 0) ++on_selected[k];
    }
  }
  std::vector<std::uint8_t> keep(static_cast<std::size_t>(n), 0);
  for (int i = 1; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const cv::Rect b = ComponentBox(stats, i);
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (on_selected[k] > 0 || area < min_px || (b & near).area() == 0) continue;
    if (subject[k] >= min_share * area) keep[k] = 255;
  }
  return MaskOfLabels(labels, keep);
}

cv::Mat AdmitStillSubjectParts(const cv::Mat& color_probability, const cv::Mat& selected,
                               const SetMotion& motion, double min_probability,
                               double min_set_share, double reach) {
  assert(color_probability.type() == CV_32FC1 && selected.type() == CV_8UC1);
  assert(selected.size() == color_probability.size());
  if (!motion.usable || motion.moves_like_set.size() != selected.size() ||
      cv::countNonZero(selected) == 0) {
    return cv::Mat::zeros(selected.size(), CV_8UC1);
  }
  const cv::Rect near = GrownBox(cv::boundingRect(selected), reach);
  cv::Mat touching;
  cv::dilate(selected, touching, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(3, 3)));
  const cv::Mat strong = color_probability >= static_cast<float>(min_probability);
  cv::Mat labels;
  cv::Mat stats;
  cv::Mat centroids;
  const int n = cv::connectedComponentsWithStats(strong, labels, stats, centroids, 8, CV_32S);
  std::vector<std::uint8_t> touches(static_cast<std::size_t>(n), 0);
  std::vector<int> like_set(static_cast<std::size_t>(n), 0);
  for (int r = 0; r < labels.rows; ++r) {
    const int* l = labels.ptr<int>(r);
    const auto* t = touching.ptr<std::uint8_t>(r);
    const auto* s = motion.moves_like_set.ptr<std::uint8_t>(r);
    for (int c = 0; c < labels.cols; ++c) {
      if (l[c] == 0) continue;
      const auto k = static_cast<std::size_t>(l[c]);
      if (t[c] != 0) touches[k] = 1;
      if (s[c] != 0) ++like_set[k];
    }
  }
  std::vector<std::uint8_t> keep(static_cast<std::size_t>(n), 0);
  for (int i = 1; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const cv::Rect b = ComponentBox(stats, i);
    if (touches[k] == 0 || (b & near) != b) continue;
    if (like_set[k] >= min_set_share * stats.at<int>(i, cv::CC_STAT_AREA)) keep[k] = 255;
  }
  return MaskOfLabels(labels, keep);
}

cv::Mat AdmitSubjectColorComponents(const cv::Mat& candidates, const cv::Mat& selected,
                                    const cv::Mat& predicted, const cv::Mat& color_probability,
                                    const SetMotion& motion, double min_mean_probability,
                                    double bridge_probability, double max_set_share, double reach) {
  assert(candidates.type() == CV_8UC1 && selected.type() == CV_8UC1);
  assert(color_probability.type() == CV_32FC1);
  assert(selected.size() == candidates.size() && color_probability.size() == candidates.size());
  assert(predicted.empty() || predicted.size() == candidates.size());
  if (!motion.usable || motion.judged.size() != candidates.size() ||
      cv::countNonZero(selected) == 0) {
    return cv::Mat::zeros(candidates.size(), CV_8UC1);
  }
  cv::Rect subject = cv::boundingRect(selected);
  if (!predicted.empty() && cv::countNonZero(predicted) > 0) {
    subject |= cv::boundingRect(predicted);
  }
  const cv::Rect near = GrownBox(subject, reach);
  // The bridges: the pixels the colour calls the subject at least `bridge_probability`, with the
  // candidates and the subject; the subject's bridge components are the ones joined to it.
  const cv::Mat bridges =
      (color_probability >= static_cast<float>(bridge_probability)) | candidates | selected;
  cv::Mat bridge_labels;
  const int bridge_count = cv::connectedComponents(bridges, bridge_labels, 8, CV_32S);
  std::vector<std::uint8_t> joined(static_cast<std::size_t>(bridge_count), 0);
  for (int r = 0; r < selected.rows; ++r) {
    const auto* s = selected.ptr<std::uint8_t>(r);
    const int* b = bridge_labels.ptr<int>(r);
    for (int c = 0; c < selected.cols; ++c) {
      if (s[c] != 0) joined[static_cast<std::size_t>(b[c])] = 1;
    }
  }
  cv::Mat labels;
  cv::Mat stats;
  cv::Mat centroids;
  const int n = cv::connectedComponentsWithStats(candidates, labels, stats, centroids, 8, CV_32S);
  const auto count = static_cast<std::size_t>(n);
  std::vector<double> color_sum(count, 0.0);
  std::vector<int> on_selected(count, 0);
  std::vector<int> judged(count, 0);
  std::vector<int> like_set(count, 0);
  // A candidate component lies within one bridge component (it is part of the bridges, and
  // connected): whether that one is joined to the subject.
  std::vector<std::uint8_t> component_joined(count, 0);
  for (int r = 0; r < labels.rows; ++r) {
    const int* l = labels.ptr<int>(r);
    const int* b = bridge_labels.ptr<int>(r);
    const float* p = color_probability.ptr<float>(r);
    const auto* j = motion.judged.ptr<std::uint8_t>(r);
    const auto* m = motion.moves_like_set.ptr<std::uint8_t>(r);
    const auto* s = selected.ptr<std::uint8_t>(r);
    for (int c = 0; c < labels.cols; ++c) {
      if (l[c] == 0) continue;
      const auto k = static_cast<std::size_t>(l[c]);
      color_sum[k] += p[c];
      if (s[c] != 0) ++on_selected[k];
      if (j[c] != 0) ++judged[k];
      if (m[c] != 0) ++like_set[k];
      component_joined[k] = joined[static_cast<std::size_t>(b[c])];
    }
  }
  std::vector<std::uint8_t> keep(count, 0);
  for (int i = 1; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (on_selected[k] > 0 || component_joined[k] == 0 ||
        (ComponentBox(stats, i) & near).area() == 0) {
      continue;
    }
    if (color_sum[k] < min_mean_probability * area) continue;
    if (like_set[k] > max_set_share * judged[k]) continue;
    keep[k] = 255;
  }
  return MaskOfLabels(labels, keep);
}

}  // namespace swan::segment
