#include "core/segment/mask_ops.h"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace swan::segment {

cv::Mat FillHoles(const cv::Mat& mask, int max_hole_px, const cv::Mat& probability) {
  cv::Mat out = (mask > 0);
  cv::Mat background = (out == 0);
  cv::Mat labels;
  cv::Mat stats;
  cv::Mat centroids;
  const int n = cv::connectedComponentsWithStats(background, labels, stats, centroids, 4, CV_32S);
  if (n <= 1) return out;
  std::vector<bool> touches_edge(static_cast<std::size_t>(n), false);
  for (int i = 1; i < n; ++i) {
    const int x = stats.at<int>(i, cv::CC_STAT_LEFT);
    const int y = stats.at<int>(i, cv::CC_STAT_TOP);
    const int w = stats.at<int>(i, cv::CC_STAT_WIDTH);
    const int h = stats.at<int>(i, cv::CC_STAT_HEIGHT);
    touches_edge[static_cast<std::size_t>(i)] =
        x == 0 || y == 0 || x + w == mask.cols || y + h == mask.rows;
  }
  std::vector<double> prob_sum(static_cast<std::size_t>(n), 0.0);
  if (!probability.empty()) {
    for (int r = 0; r < labels.rows; ++r) {
      const int* l = labels.ptr<int>(r);
      const float* p = probability.ptr<float>(r);
      for (int c = 0; c < labels.cols; ++c) {
        if (l[c] > 0) prob_sum[static_cast<std::size_t>(l[c])] += p[c];
      }
    }
  }
  std::vector<std::uint8_t> fill(static_cast<std::size_t>(n), 0);
  for (int i = 1; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (touches_edge[k]) continue;
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    const bool small = area <= max_hole_px;
    const bool looks_like_subject = !probability.empty() && prob_sum[k] / area >= 0.5;
    fill[k] = (small || looks_like_subject) ? 255 : 0;
  }
  for (int r = 0; r < labels.rows; ++r) {
    const int* l = labels.ptr<int>(r);
    std::uint8_t* o = out.ptr<std::uint8_t>(r);
    for (int c = 0; c < labels.cols; ++c) {
      if (l[c] > 0 && fill[static_cast<std::size_t>(l[c])] != 0) o[c] = 255;
    }
  }
  return out;
}

cv::Mat SelectSubjectComponents(const cv::Mat& mask, const cv::Mat& predicted,
                                const ComponentSelectionParams& params) {
  cv::Mat binary = (mask > 0);
  cv::Mat labels;
  cv::Mat stats;
  cv::Mat centroids;
  const int n = cv::connectedComponentsWithStats(binary, labels, stats, centroids, 8, CV_32S);
  cv::Mat out = cv::Mat::zeros(mask.size(), CV_8UC1);
  if (n <= 1) return out;
  const auto count = static_cast<std::size_t>(n);
  std::vector<int> overlap(count, 0);
  const bool have_prediction = !predicted.empty() && cv::countNonZero(predicted) > 0;
  if (have_prediction) {
    for (int r = 0; r < labels.rows; ++r) {
      const int* l = labels.ptr<int>(r);
      const std::uint8_t* p = predicted.ptr<std::uint8_t>(r);
      for (int c = 0; c < labels.cols; ++c) {
        if (l[c] > 0 && p[c] != 0) ++overlap[static_cast<std::size_t>(l[c])];
      }
    }
  }
  std::vector<std::uint8_t> keep(count, 0);
  bool any = false;
  if (have_prediction) {
    for (int i = 1; i < n; ++i) {
      const int area = stats.at<int>(i, cv::CC_STAT_AREA);
      if (area < params.min_component_px) continue;
      if (overlap[static_cast<std::size_t>(i)] >= params.min_overlap_fraction * area) {
        keep[static_cast<std::size_t>(i)] = 255;
        any = true;
      }
    }
  }
  if (!any) {
    const double cx = 0.5 * mask.cols;
    const double cy = 0.5 * mask.rows;
    const double sigma = 0.5 * std::hypot(mask.cols, mask.rows);
    std::vector<double> score(count, 0.0);
    double best = 0.0;
    for (int i = 1; i < n; ++i) {
      const int area = stats.at<int>(i, cv::CC_STAT_AREA);
      if (area < params.min_component_px) continue;
      const double dx = centroids.at<double>(i, 0) - cx;
      const double dy = centroids.at<double>(i, 1) - cy;
      score[static_cast<std::size_t>(i)] =
          area * std::exp(-(dx * dx + dy * dy) / (2.0 * sigma * sigma));
      best = std::max(best, score[static_cast<std::size_t>(i)]);
    }
    if (best <= 0.0) return out;
    for (int i = 1; i < n; ++i) {
      if (score[static_cast<std::size_t>(i)] >= params.keep_fraction_of_best * best) {
        keep[static_cast<std::size_t>(i)] = 255;
      }
    }
  }
  return MaskOfLabels(labels, keep);
}

cv::Mat MaskOfLabels(const cv::Mat& labels, const std::vector<std::uint8_t>& keep) {
  CV_Assert(labels.type() == CV_32S);
  cv::Mat out(labels.size(), CV_8UC1);
  for (int r = 0; r < labels.rows; ++r) {
    const int* l = labels.ptr<int>(r);
    std::uint8_t* o = out.ptr<std::uint8_t>(r);
    for (int c = 0; c < labels.cols; ++c) o[c] = keep[static_cast<std::size_t>(l[c])];
  }
  return out;
}

cv::Rect FrameMiddle(const cv::Size& size) {
  const int inset_x = static_cast<int>(std::lround(size.width / 6.0));
  const int inset_y = static_cast<int>(std::lround(size.height / 6.0));
  return {inset_x, inset_y, size.width - 2 * inset_x, size.height - 2 * inset_y};
}

cv::Mat OuterBand(const cv::Size& size) {
  cv::Mat band(size, CV_8UC1, cv::Scalar(255));
  band(FrameMiddle(size)).setTo(0);
  return band;
}

cv::Mat ComponentsReachingEdges(const cv::Mat& binary, FrameEdges edges) {
  CV_Assert(binary.type() == CV_8UC1);
  cv::Mat labels;
  const int count = cv::connectedComponents(binary, labels, 4, CV_32S);
  std::vector<std::uint8_t> reaches(static_cast<std::size_t>(count), 0);
  const int last_row = edges == FrameEdges::kTop ? 0 : labels.rows - 1;
  for (int r = 0; r < labels.rows; ++r) {
    const int* l = labels.ptr<int>(r);
    if (r == 0 || r == last_row) {
      for (int c = 0; c < labels.cols; ++c) reaches[static_cast<std::size_t>(l[c])] = 255;
    } else if (edges == FrameEdges::kAny) {
      reaches[static_cast<std::size_t>(l[0])] = 255;
      reaches[static_cast<std::size_t>(l[labels.cols - 1])] = 255;
    }
  }
  reaches[0] = 0;  // outside `binary`
  cv::Mat out(labels.size(), CV_8UC1);
  for (int r = 0; r < labels.rows; ++r) {
    const int* l = labels.ptr<int>(r);
    auto* o = out.ptr<std::uint8_t>(r);
    for (int c = 0; c < labels.cols; ++c) o[c] = reaches[static_cast<std::size_t>(l[c])];
  }
  return out;
}

cv::Mat DropComponentsByShare(const cv::Mat& mask, const cv::Mat& marked, const cv::Mat& counted,
                              double fraction, int min_counted, const cv::Mat& protect) {
  CV_Assert(mask.type() == CV_8UC1 && marked.type() == CV_8UC1 && marked.size() == mask.size());
  CV_Assert(counted.empty() || (counted.type() == CV_8UC1 && counted.size() == mask.size()));
  CV_Assert(protect.empty() || (protect.type() == CV_8UC1 && protect.size() == mask.size()));
  cv::Mat labels;
  const int count = cv::connectedComponents(mask, labels, 8, CV_32S);
  const auto components = static_cast<std::size_t>(count);
  std::vector<int> counted_px(components, 0);
  std::vector<int> marked_px(components, 0);
  std::vector<int> area_px(components, 0);
  std::vector<int> protected_px(components, 0);
  for (int r = 0; r < mask.rows; ++r) {
    const int* l = labels.ptr<int>(r);
    const auto* m = marked.ptr<std::uint8_t>(r);
    const auto* n = counted.empty() ? nullptr : counted.ptr<std::uint8_t>(r);
    const auto* p = protect.empty() ? nullptr : protect.ptr<std::uint8_t>(r);
    for (int c = 0; c < mask.cols; ++c) {
      const auto k = static_cast<std::size_t>(l[c]);
      counted_px[k] += n == nullptr ? 1 : n[c];
      marked_px[k] += m[c];
      ++area_px[k];
      if (p != nullptr && p[c] != 0) ++protected_px[k];
    }
  }
  // The protected component (0: none): the first with the most protected pixels, more of them
  // than the protected pixels outside `mask` (label 0's) and on at least half of its own.
  std::size_t kept = 0;
  for (std::size_t k = 1; k < components; ++k) {
    if (kept == 0 || protected_px[k] > protected_px[kept]) kept = k;
  }
  if (kept != 0 &&
      (protected_px[kept] <= protected_px[0] || 2 * protected_px[kept] < area_px[kept])) {
    kept = 0;
  }
  cv::Mat out = mask.clone();
  for (int r = 0; r < mask.rows; ++r) {
    const int* l = labels.ptr<int>(r);
    auto* o = out.ptr<std::uint8_t>(r);
    for (int c = 0; c < mask.cols; ++c) {
      const auto k = static_cast<std::size_t>(l[c]);
      if (l[c] != 0 && k != kept && counted_px[k] >= min_counted &&
          marked_px[k] >= fraction * counted_px[k]) {
        o[c] = 0;
      }
    }
  }
  return out;
}

}  // namespace swan::segment
