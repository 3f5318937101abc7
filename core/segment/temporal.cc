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

cv::Mat PhotometricError(const cv::Mat& current_gray, const cv::Mat& previous_gray,
                         const cv::Mat& backward_flow) {
  assert(current_gray.type() == CV_8UC1 && previous_gray.type() == CV_8UC1);
  const cv::Mat warped = WarpWithFlow(previous_gray, backward_flow, cv::BORDER_REPLICATE);
  cv::Mat error;
  cv::absdiff(current_gray, warped, error);
  error.convertTo(error, CV_32F);
  cv::blur(error, error, cv::Size(3, 3));
  return error;
}

void DistrustPropagation(cv::Mat& propagated, const cv::Mat& photometric_error, double trust_error,
                         double distrust_error) {
  assert(propagated.type() == CV_32FC1 && photometric_error.type() == CV_32FC1);
  assert(propagated.size() == photometric_error.size());
  assert(trust_error >= 0.0 && distrust_error > trust_error);
  const auto low = static_cast<float>(trust_error);
  const auto span = static_cast<float>(distrust_error - trust_error);
  for (int r = 0; r < propagated.rows; ++r) {
    const float* e = photometric_error.ptr<float>(r);
    float* p = propagated.ptr<float>(r);
    for (int c = 0; c < propagated.cols; ++c) {
      const float trust = std::clamp(1.0F - (e[c] - low) / span, 0.0F, 1.0F);
      p[c] = 0.5F + trust * (p[c] - 0.5F);
    }
  }
}

cv::Mat FuseProbabilities(const cv::Mat& color_probability, const cv::Mat& propagated,
                          double temporal_weight) {
  assert(color_probability.type() == CV_32FC1 && propagated.type() == CV_32FC1);
  assert(color_probability.size() == propagated.size());
  const auto w = static_cast<float>(temporal_weight);
  cv::Mat out(color_probability.size(), CV_32FC1);
  for (int r = 0; r < out.rows; ++r) {
    const float* a = color_probability.ptr<float>(r);
    const float* b = propagated.ptr<float>(r);
    float* o = out.ptr<float>(r);
    for (int c = 0; c < out.cols; ++c) {
      const float l = ClampedLogit(a[c]) + w * ClampedLogit(b[c]);
      o[c] = 1.0F / (1.0F + std::exp(-l));
    }
  }
  return out;
}

}  // namespace swan::segment
