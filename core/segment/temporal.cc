#include "core/segment/temporal.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

namespace swan::segment {

cv::Mat BackwardFlow(const cv::Mat& current_gray, const cv::Mat& previous_gray,
                     FlowQuality quality) {
  assert(current_gray.type() == CV_8UC1 && previous_gray.type() == CV_8UC1);
  auto dis =
      cv::DISOpticalFlow::create(quality == FlowQuality::kFast ? cv::DISOpticalFlow::PRESET_FAST
                                                               : cv::DISOpticalFlow::PRESET_MEDIUM);
  cv::Mat flow;
  dis->calc(current_gray, previous_gray, flow);
  return flow;
}

cv::Mat WarpWithFlow(const cv::Mat& previous, const cv::Mat& backward_flow,
                     cv::BorderTypes border) {
  cv::Mat map(backward_flow.size(), CV_32FC2);
  for (int r = 0; r < map.rows; ++r) {
    const auto* f = backward_flow.ptr<cv::Vec2f>(r);
    auto* m = map.ptr<cv::Vec2f>(r);
    for (int c = 0; c < map.cols; ++c) {
      m[c] = cv::Vec2f(static_cast<float>(c) + f[c][0], static_cast<float>(r) + f[c][1]);
    }
  }
  cv::Mat out;
  cv::remap(previous, out, map, cv::noArray(), cv::INTER_LINEAR, border, cv::Scalar(0));
  return out;
}

cv::Mat FuseProbabilities(const cv::Mat& color_probability, const cv::Mat& propagated,
                          double temporal_weight) {
  assert(color_probability.type() == CV_32FC1 && propagated.type() == CV_32FC1);
  assert(color_probability.size() == propagated.size());
  const auto logit = [](float p) {
    p = std::clamp(p, kMinProbability, 1.0F - kMinProbability);
    return std::log(p / (1.0F - p));
  };
  const auto w = static_cast<float>(temporal_weight);
  cv::Mat out(color_probability.size(), CV_32FC1);
  for (int r = 0; r < out.rows; ++r) {
    const float* a = color_probability.ptr<float>(r);
    const float* b = propagated.ptr<float>(r);
    float* o = out.ptr<float>(r);
    for (int c = 0; c < out.cols; ++c) {
      const float l = logit(a[c]) + w * logit(b[c]);
      o[c] = 1.0F / (1.0F + std::exp(-l));
    }
  }
  return out;
}

}  // namespace swan::segment
