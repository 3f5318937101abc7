#include "core/segment/background_plate.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdlib>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/segment/mask_ops.h"

namespace swan::segment {
namespace {

// A colour differing by tolerance * (1 + kEvidenceRamp) or more is full foreground evidence; at
// the tolerance or less full background evidence; linear between.
constexpr double kEvidenceRamp = 2.0;

struct Cluster {
  float sum[3] = {0.0F, 0.0F, 0.0F};
  int count = 0;
  cv::Vec3b mean;  // sum / count, kept up to date by Add
  void Add(const cv::Vec3b& px) {
    for (int ch = 0; ch < 3; ++ch) sum[ch] += static_cast<float>(px[ch]);
    ++count;
    const auto n = static_cast<float>(count);
    for (int ch = 0; ch < 3; ++ch) mean[ch] = cv::saturate_cast<std::uint8_t>(sum[ch] / n);
  }
};

}  // namespace

int PlateColorDistance(const cv::Vec3b& a, const cv::Vec3b& b, double shadow_luma_weight) {
  const int dy = static_cast<int>(a[0]) - static_cast<int>(b[0]);
  // `a` darker than `b` (a shadow over the plate colour b) counts less.
  const int luma = dy >= 0 ? dy : static_cast<int>(std::lround(-dy * shadow_luma_weight));
  const int cr = std::abs(static_cast<int>(a[1]) - static_cast<int>(b[1]));
  const int cb = std::abs(static_cast<int>(a[2]) - static_cast<int>(b[2]));
  return std::max({luma, cr, cb});
}

BackgroundPlate LearnBackgroundPlate(const std::vector<cv::Mat>& frames,
                                     const PlateParams& params) {
  BackgroundPlate plate;
  plate.frames = static_cast<int>(frames.size());
  if (frames.size() < 3) return plate;
  const cv::Size size = frames.front().size();
  const int pixels = size.area();
  const int k = std::max(1, params.clusters);
  std::vector<Cluster> clusters(static_cast<std::size_t>(pixels) * static_cast<std::size_t>(k));
  const auto clusters_at = [&](int r, int c) {
    return &clusters[(static_cast<std::size_t>(r) * static_cast<std::size_t>(size.width) +
                      static_cast<std::size_t>(c)) *
                     static_cast<std::size_t>(k)];
  };
  for (const cv::Mat& frame : frames) {
    assert(frame.type() == CV_8UC3 && frame.size() == size);
    for (int r = 0; r < size.height; ++r) {
      const auto* px = frame.ptr<cv::Vec3b>(r);
      for (int c = 0; c < size.width; ++c) {
        Cluster* cl = clusters_at(r, c);
        int best = -1;
        int best_distance = params.tolerance + 1;
        int weakest = 0;
        for (int j = 0; j < k; ++j) {
          if (cl[j].count == 0) {
            weakest = j;
            continue;
          }
          const int d = PlateColorDistance(px[c], cl[j].mean, params.shadow_luma_weight);
          if (d < best_distance) {
            best_distance = d;
            best = j;
          }
          if (cl[j].count < cl[weakest].count) weakest = j;
        }
        if (best < 0) {
          best = weakest;
          cl[best] = Cluster{};
        }
        cl[best].Add(px[c]);
      }
    }
  }
  plate.color.create(size, CV_8UC3);
  plate.support.create(size, CV_32FC1);
  const float n = static_cast<float>(frames.size());
  for (int r = 0; r < size.height; ++r) {
    auto* color = plate.color.ptr<cv::Vec3b>(r);
    auto* support = plate.support.ptr<float>(r);
    for (int c = 0; c < size.width; ++c) {
      const Cluster* cl = clusters_at(r, c);
      const Cluster* top = std::max_element(
          cl, cl + k, [](const Cluster& a, const Cluster& b) { return a.count < b.count; });
      color[c] = top->mean;
      support[c] = static_cast<float>(top->count) / n;
    }
  }

  // Still camera? The textured pixels of the middle frame's outer band (where the subject rarely
  // is) must mostly keep one colour over the clip.
  cv::Mat luma;
  cv::extractChannel(frames[frames.size() / 2], luma, 0);
  cv::Mat gx;
  cv::Mat gy;
  cv::Sobel(luma, gx, CV_32F, 1, 0);
  cv::Sobel(luma, gy, CV_32F, 0, 1);
  cv::Mat magnitude;
  cv::magnitude(gx, gy, magnitude);
  const cv::Mat band = OuterBand(size);
  // Sobel's 3x3 kernel sums to 8 times the per-pixel difference; the outermost pixels see the
  // reflected border.
  const cv::Mat textured = (magnitude >= 8.0 * params.texture_gradient) & band;
  cv::rectangle(textured, cv::Rect(0, 0, size.width, size.height), cv::Scalar(0));
  const int textured_px = cv::countNonZero(textured);
  const int stable_px =
      cv::countNonZero(textured & (plate.support >= static_cast<float>(params.still_support)));
  plate.textured_band_fraction =
      static_cast<double>(textured_px) / std::max(1, cv::countNonZero(band));
  plate.stable_textured_fraction =
      textured_px > 0 ? static_cast<double>(stable_px) / textured_px : 0.0;
  plate.usable = plate.textured_band_fraction >= params.min_textured_band_fraction &&
                 plate.stable_textured_fraction >= params.min_stable_textured_fraction;
  return plate;
}

cv::Mat PlateForegroundProbability(const BackgroundPlate& plate, const cv::Mat& ycc,
                                   const PlateParams& params) {
  cv::Mat out(ycc.size(), CV_32FC1, cv::Scalar(0.5));
  if (!plate.usable || plate.color.size() != ycc.size()) return out;
  const double p = std::clamp(params.evidence_probability, 0.5, 0.999);
  const auto full_logit = static_cast<float>(std::log(p / (1.0 - p)));
  const auto support_start = static_cast<float>(params.evidence_support_start);
  const auto support_full =
      std::max(support_start + 1e-3F, static_cast<float>(params.evidence_support_full));
  const auto tolerance = static_cast<float>(params.tolerance);
  const auto ramp = static_cast<float>(kEvidenceRamp * params.tolerance);
  for (int r = 0; r < ycc.rows; ++r) {
    const auto* px = ycc.ptr<cv::Vec3b>(r);
    const auto* color = plate.color.ptr<cv::Vec3b>(r);
    const float* support = plate.support.ptr<float>(r);
    float* o = out.ptr<float>(r);
    for (int c = 0; c < ycc.cols; ++c) {
      const float s =
          std::clamp((support[c] - support_start) / (support_full - support_start), 0.0F, 1.0F);
      if (s <= 0.0F) continue;
      const auto d =
          static_cast<float>(PlateColorDistance(px[c], color[c], params.shadow_luma_weight));
      const float e = std::clamp((d - tolerance) / ramp, 0.0F, 1.0F);  // 0 match .. 1 differs
      const float l = s * full_logit * (2.0F * e - 1.0F);
      o[c] = 1.0F / (1.0F + std::exp(-l));
    }
  }
  return out;
}

cv::Mat SkyAtInfinity(const BackgroundPlate& plate, const PlateParams& params) {
  if (plate.support.empty()) return {};
  return ComponentsReachingEdges(plate.support >= static_cast<float>(params.sky_support),
                                 FrameEdges::kTop);
}

cv::Mat SkyForegroundProbability(const BackgroundPlate& plate, const cv::Mat& sky,
                                 const cv::Mat& ycc, const PlateParams& params) {
  cv::Mat out(ycc.size(), CV_32FC1, cv::Scalar(0.5));
  if (sky.empty() || sky.size() != ycc.size() || plate.color.size() != ycc.size()) return out;
  const auto background =
      static_cast<float>(1.0 - std::clamp(params.evidence_probability, 0.5, 0.999));
  for (int r = 0; r < ycc.rows; ++r) {
    const auto* px = ycc.ptr<cv::Vec3b>(r);
    const auto* color = plate.color.ptr<cv::Vec3b>(r);
    const auto* s = sky.ptr<std::uint8_t>(r);
    float* o = out.ptr<float>(r);
    for (int c = 0; c < ycc.cols; ++c) {
      if (s[c] != 0 &&
          PlateColorDistance(px[c], color[c], params.shadow_luma_weight) <= params.tolerance) {
        o[c] = background;
      }
    }
  }
  return out;
}

cv::Mat RemoveStaticComponents(const cv::Mat& mask, const BackgroundPlate& plate,
                               const cv::Mat& ycc, const PlateParams& params) {
  if (!plate.usable || plate.color.size() != mask.size()) return mask;
  // Pixels showing a near-certain plate colour first: a component of the subject that the colour
  // model grew into the set comes apart from it here.
  cv::Mat out = mask.clone();
  cv::Mat still(mask.size(), CV_8UC1, cv::Scalar(0));
  const auto component_support = static_cast<float>(params.static_support);
  const auto pixel_support = static_cast<float>(params.static_pixel_support);
  for (int r = 0; r < mask.rows; ++r) {
    const auto* px = ycc.ptr<cv::Vec3b>(r);
    const auto* color = plate.color.ptr<cv::Vec3b>(r);
    const float* support = plate.support.ptr<float>(r);
    auto* o = out.ptr<std::uint8_t>(r);
    auto* st = still.ptr<std::uint8_t>(r);
    for (int c = 0; c < mask.cols; ++c) {
      if (o[c] == 0 || support[c] < component_support ||
          PlateColorDistance(px[c], color[c], params.shadow_luma_weight) > params.tolerance) {
        continue;
      }
      st[c] = 1;
      if (support[c] >= pixel_support) o[c] = 0;
    }
  }
  // Then the components that mostly show the plate.
  return DropComponentsByShare(out, still, cv::Mat(), params.static_component_fraction);
}

}  // namespace swan::segment
