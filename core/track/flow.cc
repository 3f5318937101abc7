#include "core/track/flow.h"

#include <algorithm>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/optflow/rlofflow.hpp>
#include <opencv2/video/tracking.hpp>
#include <string>

namespace swan::track {
namespace {

Point ClampToImage(const Point& p, int width, int height) {
  return {std::clamp(p.x(), 0.0F, static_cast<float>(width)),
          std::clamp(p.y(), 0.0F, static_cast<float>(height))};
}

bool FailsConsistency(const Point& p, const Point& forward, const Point& back,
                      const FlowParams& params) {
  const Point round_trip = back - p;
  const Point backward = back - forward;
  const double lhs = round_trip.squaredNorm();
  const Point fwd = forward - p;
  const double rhs =
      params.fb_relative * (fwd.squaredNorm() + backward.squaredNorm()) + params.fb_absolute_px2;
  return lhs > rhs;
}

cv::Mat Gray(const cv::Mat& bgr) {
  cv::Mat gray;
  cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  return gray;
}

class DisEstimator final : public FlowEstimator {
 public:
  DisEstimator(const Video& video, const FlowParams& params) : video_(video), params_(params) {
    int preset = cv::DISOpticalFlow::PRESET_MEDIUM;
    if (params.dis_preset == DisPreset::kFast) preset = cv::DISOpticalFlow::PRESET_FAST;
    if (params.dis_preset == DisPreset::kUltrafast) preset = cv::DISOpticalFlow::PRESET_ULTRAFAST;
    dis_ = cv::DISOpticalFlow::create(preset);
    // "fine": the medium preset's search refined down to the full resolution (OpenCV's presets
    // stop at half resolution, finest scale 1).
    if (params.dis_preset == DisPreset::kFine) dis_->setFinestScale(0);
  }

  Expected<std::vector<FlowPoint>> Advance(int frame, const Points& points) override {
    if (frame != cached_frame_) {
      try {
        const cv::Mat a = frame == gray_next_frame_ ? gray_next_ : Gray(video_.Frame(frame));
        const cv::Mat b = Gray(video_.Frame(frame + 1));
        forward_.release();
        backward_.release();
        dis_->calc(a, b, forward_);
        dis_->calc(b, a, backward_);
        gray_next_ = b;
        gray_next_frame_ = frame + 1;
      } catch (const cv::Exception& e) {
        return MakeError(ErrorCode::kInternal, "DIS optical flow failed on frame " +
                                                   std::to_string(frame) + ": " + e.what());
      }
      cached_frame_ = frame;
    }
    std::vector<FlowPoint> out(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Point& p = points[i];
      const Point q = p + SampleBilinear2(forward_, p);
      const Point back = q + SampleBilinear2(backward_, q);
      out[i].occluded = FailsConsistency(p, q, back, params_);
      out[i].position = ClampToImage(q, video_.Width(), video_.Height());
    }
    return out;
  }

 private:
  const Video& video_;
  FlowParams params_;
  cv::Ptr<cv::DISOpticalFlow> dis_;
  int cached_frame_ = -1;
  cv::Mat forward_;
  cv::Mat backward_;
  cv::Mat gray_next_;
  int gray_next_frame_ = -1;
};

// PyrLK and RLOF share the forward-backward driver; they differ in the call.
class SparseEstimator final : public FlowEstimator {
 public:
  SparseEstimator(const Video& video, const FlowParams& params) : video_(video), params_(params) {}

  Expected<std::vector<FlowPoint>> Advance(int frame, const Points& points) override {
    std::vector<FlowPoint> out(points.size());
    if (points.empty()) return out;
    // OpenCV's sparse flow works with the pixel-corner origin of cv::Point2f, i.e. the pixel
    // centre convention minus 0.5.
    std::vector<cv::Point2f> p0(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      p0[i] = {points[i].x() - 0.5F, points[i].y() - 0.5F};
    }
    std::vector<cv::Point2f> p1;
    std::vector<cv::Point2f> p2;
    std::vector<std::uint8_t> s1;
    std::vector<std::uint8_t> s2;
    try {
      const cv::Mat a = video_.Frame(frame);
      const cv::Mat b = video_.Frame(frame + 1);
      Track(a, b, p0, p1, s1);
      Track(b, a, p1, p2, s2);
    } catch (const cv::Exception& e) {
      return MakeError(ErrorCode::kInternal, std::string(Name()) +
                                                 " optical flow failed on frame " +
                                                 std::to_string(frame) + ": " + e.what());
    }
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Point q(p1[i].x + 0.5F, p1[i].y + 0.5F);
      const Point back(p2[i].x + 0.5F, p2[i].y + 0.5F);
      out[i].occluded = s1[i] == 0 || s2[i] == 0 || FailsConsistency(points[i], q, back, params_);
      out[i].position = s1[i] != 0 ? ClampToImage(q, video_.Width(), video_.Height()) : points[i];
    }
    return out;
  }

 private:
  [[nodiscard]] const char* Name() const {
    return params_.method == FlowMethod::kRlof ? "RLOF" : "pyramidal Lucas-Kanade";
  }

  void Track(const cv::Mat& a, const cv::Mat& b, const std::vector<cv::Point2f>& from,
             std::vector<cv::Point2f>& to, std::vector<std::uint8_t>& status) const {
    std::vector<float> err;
    if (params_.method == FlowMethod::kRlof) {
      auto rlof = cv::makePtr<cv::optflow::RLOFOpticalFlowParameter>();
      rlof->setLargeWinSize(params_.window_px);
      rlof->setMaxLevel(params_.pyramid_levels);
      to = from;
      cv::optflow::calcOpticalFlowSparseRLOF(a, b, from, to, status, err, rlof, 0.0F);
    } else {
      const cv::Mat ga = Gray(a);
      const cv::Mat gb = Gray(b);
      cv::calcOpticalFlowPyrLK(ga, gb, from, to, status, err,
                               cv::Size(params_.window_px, params_.window_px),
                               params_.pyramid_levels);
    }
  }

  const Video& video_;
  FlowParams params_;
};

}  // namespace

const char* DisPresetName(DisPreset preset) {
  switch (preset) {
    case DisPreset::kUltrafast:
      return "ultrafast";
    case DisPreset::kFast:
      return "fast";
    case DisPreset::kMedium:
      return "medium";
    case DisPreset::kFine:
      return "fine";
  }
  return "?";
}

Expected<void> FlowParams::Validate() const {
  if (window_px < 5 || window_px > 101 || window_px % 2 == 0) {
    return MakeError(ErrorCode::kInvalidParams,
                     "flow window " + std::to_string(window_px) + " px must be odd, in [5, 101]");
  }
  if (pyramid_levels < 0 || pyramid_levels > 8) {
    return MakeError(
        ErrorCode::kInvalidParams,
        "flow pyramid levels " + std::to_string(pyramid_levels) + " must be in [0, 8]");
  }
  if (!(fb_relative >= 0.0) || !(fb_absolute_px2 >= 0.0)) {
    return MakeError(ErrorCode::kInvalidParams, "forward-backward thresholds must be non-negative");
  }
  return {};
}

Expected<std::unique_ptr<FlowEstimator>> MakeFlowEstimator(const Video& video,
                                                           const FlowParams& params) {
  if (auto ok = params.Validate(); !ok) return tl::unexpected<Error>(ok.error());
  std::unique_ptr<FlowEstimator> estimator;
  if (params.method == FlowMethod::kDis) {
    estimator = std::make_unique<DisEstimator>(video, params);
  } else {
    estimator = std::make_unique<SparseEstimator>(video, params);
  }
  return estimator;
}

}  // namespace swan::track
