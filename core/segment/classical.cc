#include "core/segment/classical.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <deque>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <sstream>

#include "core/segment/background_plate.h"
#include "core/segment/set_motion.h"
#include "core/segment/temporal.h"
#include "core/studio/studio_scene.h"

namespace swan::segment {
namespace {

// The studio's diffuse irradiance spans roughly these multiples of the albedo (sky fill alone in
// the shade up to key plus sky on surfaces facing the light; studio_scene.h StudioLighting).
constexpr float kShadeLevels[] = {0.4F, 0.65F, 0.9F, 1.15F};

// Soft-mask blur before upsampling (working pixels): turns the binary working mask into a ramp
// whose 0.5 level is the smooth boundary and whose 0.15..0.85 part is the band re-decided by
// colour at full resolution.
constexpr double kUpsampleBlurSigma = 0.8;
constexpr float kBandLow = 0.15F;
constexpr float kBandHigh = 0.85F;

// GrabCut runs on the bounding box of the plausible subject grown by this fraction of its larger
// side (and at least kRoiMarginMinPx), so it sees enough background around the subject.
constexpr double kRoiMarginFraction = 0.15;
constexpr int kRoiMarginMinPx = 8;
// GrabCut fits 5-component GMMs per class; with fewer samples than this a class is not fitted
// and the fused map is used as it is.
constexpr int kMinGrabCutSamples = 32;
// Interior pixels are learned as background only below this colour probability.
constexpr float kInteriorMaxProbability = 0.25F;
// Without a prediction, a GrabCut result smaller than this fraction of the evidence is refused.
constexpr double kMinGrabCutKeepFraction = 0.3;
// The background plate is learned from at most this many frames, sampled evenly.
constexpr int kMaxPlateFrames = 64;
// The set's motion is measured against the frame this many frames away, the next gap tried when
// the set barely moves (a camera slowing down).
constexpr int kMotionGaps[] = {1, 2, 4};

float SrgbEncode(float linear) {
  linear = std::clamp(linear, 0.0F, 1.0F);
  return linear <= 0.0031308F ? 12.92F * linear : 1.055F * std::pow(linear, 1.0F / 2.4F) - 0.055F;
}

cv::Mat ToFloat(const cv::Mat& mask) {
  cv::Mat f;
  mask.convertTo(f, CV_32F, 1.0 / 255.0);
  return f;
}

cv::Rect Grow(const cv::Rect& r, const cv::Size& bounds) {
  const int margin =
      std::max(kRoiMarginMinPx,
               static_cast<int>(std::lround(kRoiMarginFraction * std::max(r.width, r.height))));
  cv::Rect grown(r.x - margin, r.y - margin, r.width + 2 * margin, r.height + 2 * margin);
  return grown & cv::Rect(0, 0, bounds.width, bounds.height);
}

// GrabCut on `bgr` seeded from `fused`; returns the binary (0/255) result. Falls back to the
// thresholded map when a class has too few samples or OpenCV refuses. `bgd_model` and `fgd_model`
// carry GrabCut's colour mixtures from frame to frame (empty: initialise them).
cv::Mat RefineWithGrabCut(const cv::Mat& bgr, const cv::Mat& fused, const cv::Mat& predicted,
                          const ClassicalParams& params, cv::Mat& bgd_model, cv::Mat& fgd_model) {
  const cv::Mat plausible = fused >= 0.5F;
  cv::Mat seed_region = plausible.clone();
  if (!predicted.empty()) seed_region |= predicted;
  const cv::Rect roi = Grow(cv::boundingRect(seed_region), bgr.size());
  const auto hard = static_cast<float>(params.hard_label_probability);
  cv::Mat labels(fused.size(), CV_8UC1, cv::Scalar(cv::GC_BGD));
  int fg_count = 0;
  int bg_count = 0;
  for (int r = roi.y; r < roi.y + roi.height; ++r) {
    const float* p = fused.ptr<float>(r);
    std::uint8_t* l = labels.ptr<std::uint8_t>(r);
    for (int c = roi.x; c < roi.x + roi.width; ++c) {
      if (p[c] >= hard) {
        l[c] = cv::GC_FGD;
      } else if (p[c] >= 0.5F) {
        l[c] = cv::GC_PR_FGD;
      } else if (p[c] > 1.0F - hard) {
        l[c] = cv::GC_PR_BGD;
      } else {
        l[c] = cv::GC_BGD;
      }
      if (p[c] >= 0.5F) {
        ++fg_count;
      } else {
        ++bg_count;
      }
    }
  }
  cv::Mat result = plausible.clone();
  if (params.grabcut_iterations <= 0 || fg_count < kMinGrabCutSamples ||
      bg_count < kMinGrabCutSamples) {
    return result;
  }
  cv::Mat roi_labels = labels(roi).clone();
  // The colour mixtures start from the previous frame's (GC_EVAL: no k-means); the first frame,
  // or one after a failure, initialises them from the labels.
  const bool warm = !bgd_model.empty() && !fgd_model.empty();
  try {
    // GrabCut's GMM initialisation draws from OpenCV's thread-local RNG: seed it for
    // reproducible masks.
    cv::theRNG().state = static_cast<std::uint64_t>(params.seed) * 0x9E3779B97F4A7C15ULL + 1;
    cv::grabCut(bgr(roi), roi_labels, cv::Rect(), bgd_model, fgd_model, params.grabcut_iterations,
                warm ? cv::GC_EVAL : cv::GC_INIT_WITH_MASK);
  } catch (const cv::Exception&) {
    bgd_model.release();
    fgd_model.release();
    return result;
  }
  cv::Mat refined = cv::Mat::zeros(fused.size(), CV_8UC1);
  cv::Mat roi_result = (roi_labels & 1) * 255;
  roi_result.copyTo(refined(roi));
  // A subject first seen (no prediction, no subject colours yet) can be small and its colours
  // close to GrabCut's background mixture, which then erases it; keep the evidence instead.
  if (predicted.empty() &&
      cv::countNonZero(refined) < kMinGrabCutKeepFraction * cv::countNonZero(result)) {
    return result;
  }
  return refined;
}

}  // namespace

Expected<void> ClassicalParams::Validate() const {
  if (hard_label_probability <= 0.5) {
    return MakeError(ErrorCode::kInvalidParams,
                     "segment.hard_label_probability = " + std::to_string(hard_label_probability) +
                         " must be above 0.5");
  }
  if (!(start_fraction >= 0.0 && start_fraction <= 1.0)) {
    return MakeError(ErrorCode::kInvalidParams,
                     "segment.start_fraction = " + std::to_string(start_fraction) +
                         " must be in [0, 1] (0: the first frame, 0.5: mid-clip)");
  }
  if (!(moving_restart_fraction >= 0.0 && moving_restart_fraction <= 1.0)) {
    return MakeError(
        ErrorCode::kInvalidParams,
        "segment.moving_restart_fraction = " + std::to_string(moving_restart_fraction) +
            " must be in [0, 1] (0: restart_frames alone, 1: the whole clip again)");
  }
  if (restart_frames < 0) {
    return MakeError(
        ErrorCode::kInvalidParams,
        "segment.restart_frames = " + std::to_string(restart_frames) + " must be 0 or more");
  }
  if (flow_distrust_error <= flow_trust_error) {
    return MakeError(
        ErrorCode::kInvalidParams,
        "segment.flow_distrust_error = " + std::to_string(flow_distrust_error) +
            " must be above segment.flow_trust_error = " + std::to_string(flow_trust_error) +
            "; raise flow_distrust_error or lower flow_trust_error");
  }
  return {};
}

const ParamTable<ClassicalParams>& ClassicalParamTable() {
  static const auto table =
      ParamTable<ClassicalParams>("segment")
          .Int("work_width_px", &ClassicalParams::work_width_px, "px", 32, 4096,
               "Classical: width of the working resolution (colour model, flow, GrabCut)")
          .Double("border_fraction", &ClassicalParams::border_fraction, "", 0.005, 0.25,
                  "Classical: frame border taken as background (fraction of the shorter side)")
          .Double("color_memory", &ClassicalParams::color_memory, "", 0.0, 0.99,
                  "Classical: colour statistics kept from one frame to the next")
          .Double("interior_background_weight", &ClassicalParams::interior_background_weight, "",
                  0.0, 10.0, "Classical: weight of background learned away from the border")
          .Double("temporal_weight", &ClassicalParams::temporal_weight, "", 0.0, 10.0,
                  "Classical: weight of the flow-propagated previous mask against colour")
          .Double("propagation_blur_px", &ClassicalParams::propagation_blur_px, "px", 0.0, 20.0,
                  "Classical: blur of the propagated mask (working px)")
          .Double("flow_trust_error", &ClassicalParams::flow_trust_error, "grey levels", 0.0, 255.0,
                  "Classical: flow error (mean grey-level difference) up to which the "
                  "propagated mask is trusted")
          .Double("flow_distrust_error", &ClassicalParams::flow_distrust_error, "grey levels", 0.0,
                  512.0,
                  "Classical: flow error from which the propagated mask says nothing "
                  "(above flow_trust_error)")
          .Double("start_fraction", &ClassicalParams::start_fraction, "", 0.0, 1.0,
                  "Classical: where in the clip the pass begins (fraction of its length); it "
                  "goes forward to the end, then back to the first frame")
          .Int("restart_frames", &ClassicalParams::restart_frames, "frames", 0, 1000,
               "Classical: first frames of the pass segmented again on the way back")
          .Double("moving_restart_fraction", &ClassicalParams::moving_restart_fraction, "", 0.0,
                  1.0,
                  "Classical: under a moving camera over a textured set, the least fraction of "
                  "the clip segmented again on the way back")
          .Int("grabcut_iterations", &ClassicalParams::grabcut_iterations, "", 0, 10,
               "Classical: GrabCut iterations (0: no GrabCut)")
          .Double("hard_label_probability", &ClassicalParams::hard_label_probability, "", 0.5, 1.0,
                  "Classical: probability beyond which GrabCut labels are fixed")
          .Double("min_subject_fraction", &ClassicalParams::min_subject_fraction, "", 0.0, 0.5,
                  "Classical: smallest subject or component (fraction of the frame)")
          .Double("max_hole_fraction", &ClassicalParams::max_hole_fraction, "", 0.0, 0.5,
                  "Classical: holes up to this fraction of the frame are filled")
          .Double("prompt_color_weight", &ClassicalParams::prompt_color_weight, "", 0.0, 10.0,
                  "Classical: weight of the segmentation prompt's colour words")
          .Double("boundary_color_weight", &ClassicalParams::boundary_color_weight, "", 0.0, 1.0,
                  "Classical: weight of colour when re-deciding the boundary at full size")
          .Double("plate_weight", &ClassicalParams::plate_weight, "", 0.0, 10.0,
                  "Classical: weight of a still camera's background plate (0: never use one)")
          .Int("plate_tolerance", &ClassicalParams::plate_tolerance, "", 1, 128,
               "Classical: colour difference (8-bit YCrCb) still matching the background plate")
          .Double("motion_weight", &ClassicalParams::motion_weight, "", 0.0, 10.0,
                  "Classical: weight of a moving camera's set motion (0: never use it)")
          .Int("seed", &ClassicalParams::seed, "", std::int64_t{0}, std::int64_t{1} << 53,
               "Classical: seed of GrabCut's model initialisation");
  return table;
}

std::vector<cv::Vec3b> PromptColors(const std::string& prompt) {
  std::set<std::string> names;
  for (const auto& name : studio::StudioColorNames()) names.insert(name);
  std::string lower;
  for (char ch : prompt) {
    const auto u = static_cast<unsigned char>(ch);
    lower.push_back(std::isalpha(u) != 0 ? static_cast<char>(std::tolower(u)) : ' ');
  }
  std::istringstream words(lower);
  std::string word;
  std::string modifier;
  std::string phrase;
  while (words >> word) {
    if (word == "light" || word == "dark" || word == "pale" || word == "bright") {
      modifier = word;
      continue;
    }
    if (names.count(word) != 0) {
      if (!phrase.empty()) phrase += ", ";
      phrase += modifier.empty() ? word : modifier + " " + word;
    }
    modifier.clear();
  }
  std::vector<cv::Vec3b> out;
  if (phrase.empty()) return out;
  auto albedos = studio::ParseStudioColors(phrase);
  if (!albedos) return out;
  cv::Mat bgr(1, static_cast<int>(albedos->size() * std::size(kShadeLevels)), CV_8UC3);
  int i = 0;
  for (const auto& a : *albedos) {
    for (float shade : kShadeLevels) {
      bgr.at<cv::Vec3b>(0, i++) =
          cv::Vec3b(cv::saturate_cast<std::uint8_t>(255.0F * SrgbEncode(a.z() * shade)),
                    cv::saturate_cast<std::uint8_t>(255.0F * SrgbEncode(a.y() * shade)),
                    cv::saturate_cast<std::uint8_t>(255.0F * SrgbEncode(a.x() * shade)));
    }
  }
  cv::Mat ycc;
  cv::cvtColor(bgr, ycc, cv::COLOR_BGR2YCrCb);
  for (int k = 0; k < ycc.cols; ++k) out.push_back(ycc.at<cv::Vec3b>(0, k));
  return out;
}

Expected<void> CheckEmptyMasks(const MaskSequence& masks, double fps, const std::string& backend,
                               const std::string& advice, Diagnostics& diagnostics) {
  const int n = masks.FrameCount();
  int empty = 0;
  for (int i = 0; i < n;) {
    if (masks.Area(i) != 0) {
      ++i;
      continue;
    }
    int j = i;
    while (j < n && masks.Area(j) == 0) ++j;
    empty += j - i;
    std::ostringstream msg;
    msg.precision(2);
    msg << std::fixed << "no subject found in frame" << (j - i > 1 ? "s " : " ") << i;
    if (j - i > 1) msg << "-" << (j - 1);
    msg << " (t = " << i / fps << " s";
    if (j - i > 1) msg << " to " << (j - 1) / fps << " s";
    msg << "); " << (j - i > 1 ? "their masks are" : "its mask is") << " empty";
    diagnostics.push_back(Diagnostic{Severity::kWarning, "segment.empty-frames", std::nullopt,
                                     fps > 0.0 ? std::optional<double>(i / fps) : std::nullopt,
                                     msg.str()});
    i = j;
  }
  if (n > 0 && empty == n) {
    return MakeError(ErrorCode::kInfeasible, "segment (" + backend +
                                                 "): no subject found in any of the " +
                                                 std::to_string(n) + " frames; " + advice);
  }
  return {};
}

Expected<SegmentResult> SegmentClassical(const Video& video, const ClassicalParams& params,
                                         const std::string& segmentation_prompt,
                                         const Progress& progress) {
  if (auto ok = params.Validate(); !ok) return tl::unexpected<Error>(ok.error());
  if (video.FrameCount() == 0 || video.Width() <= 0 || video.Height() <= 0) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "segment (classical): the video has no frames; run the video stage first");
  }
  const int width = video.Width();
  const int height = video.Height();
  const double scale = std::min(1.0, static_cast<double>(params.work_width_px) / width);
  const bool downscaled = scale < 1.0;
  const cv::Size work(std::max(16, static_cast<int>(std::lround(width * scale))),
                      std::max(16, static_cast<int>(std::lround(height * scale))));
  const int work_px = work.area();

  ColorModelParams cm;
  cm.border_fraction = params.border_fraction;
  cm.memory = params.color_memory;
  cm.interior_weight = params.interior_background_weight;
  ColorModel model(cm);
  model.AddForegroundPrior(PromptColors(segmentation_prompt), params.prompt_color_weight);

  ComponentSelectionParams selection;
  selection.min_component_px =
      std::max(4, static_cast<int>(std::lround(params.min_subject_fraction * work_px)));
  const int min_subject_px = selection.min_component_px;
  const int max_hole_px = static_cast<int>(std::lround(params.max_hole_fraction * work_px));
  const cv::Mat kernel3 = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(3, 3));
  const cv::Mat kernel5 = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(5, 5));

  SegmentResult result;
  // Frame t at the working resolution (a header into the video when it is not downscaled).
  const auto work_frame = [&](int t) {
    if (!downscaled) return video.Frame(t);
    cv::Mat small;
    cv::resize(video.Frame(t), small, work, 0, 0, cv::INTER_AREA);
    return small;
  };
  // The background plate of a still camera, learned from frames sampled over the whole clip.
  // Working frames made before the per-frame pass (the plate's samples, BGR and YCrCb; the set
  // motion's frames ahead) are kept for that pass, not made twice.
  PlateParams plate_params;
  plate_params.tolerance = params.plate_tolerance;
  BackgroundPlate plate;
  std::vector<cv::Mat> sampled_small(static_cast<std::size_t>(video.FrameCount()));
  std::vector<cv::Mat> sampled_ycc(static_cast<std::size_t>(video.FrameCount()));
  if (params.plate_weight > 0.0) {
    std::vector<cv::Mat> samples;
    const int count = std::min(video.FrameCount(), kMaxPlateFrames);
    for (int i = 0; i < count; ++i) {
      const int t = count == 1
                        ? 0
                        : static_cast<int>(std::lround(static_cast<double>(i) *
                                                       (video.FrameCount() - 1) / (count - 1)));
      cv::Mat& small = sampled_small[static_cast<std::size_t>(t)];
      small = work_frame(t);
      cv::Mat& ycc = sampled_ycc[static_cast<std::size_t>(t)];
      cv::cvtColor(small, ycc, cv::COLOR_BGR2YCrCb);
      samples.push_back(ycc);
    }
    plate = LearnBackgroundPlate(samples, plate_params);
    const auto percent = [](double f) { return std::to_string(std::lround(100.0 * f)) + " %"; };
    std::string what;
    if (plate.usable) {
      what = "still camera: background plate learned from " + std::to_string(plate.frames) +
             " frames (" + percent(plate.stable_textured_fraction) +
             " of the textured set keeps one colour)";
    } else if (plate.textured_band_fraction < plate_params.min_textured_band_fraction) {
      what = "plain set (" + percent(plate.textured_band_fraction) +
             " of the frame edges textured): no background plate";
    } else {
      what = "moving camera (" + percent(plate.stable_textured_fraction) +
             " of the textured set keeps one colour): no background plate";
    }
    result.diagnostics.push_back(
        Diagnostic{Severity::kInfo, "segment.background-plate", std::nullopt, std::nullopt, what});
  }
  result.masks = MaskSequence(width, height);
  result.masks.Reserve(video.FrameCount());
  // The order of the pass: from `start` forward to the last frame, then from `turn` - 1 back to
  // the first, seeded by frame `turn`'s mask; the frames start .. turn - 1, segmented before the
  // colour model knew the subject, are segmented again on the way back.
  // Under a moving camera over a textured set the pass begins at the first frame: there the set's
  // motion, which needs no learned colours, finds the subject, while a cold start mid-clip can
  // lock onto a prop that the colour model prefers (measured on horse-gallop-cluttered).
  const int frame_count = video.FrameCount();
  const bool moving_over_texture =
      params.plate_weight > 0.0 && !plate.usable &&
      plate.textured_band_fraction >= plate_params.min_textured_band_fraction;
  const double start_fraction = moving_over_texture ? 0.0 : params.start_fraction;
  // Under such a camera, the sky at infinity is the part of the plate that still keeps its colour
  // (background_plate.h SkyAtInfinity): the set's motion cannot tell it from a followed subject,
  // and its clouds' white can be the subject's (measured on bird-flap-cluttered).
  const cv::Mat sky = moving_over_texture ? SkyAtInfinity(plate, plate_params) : cv::Mat();
  const int sky_px = sky.empty() ? 0 : cv::countNonZero(sky);
  if (moving_over_texture) {
    result.diagnostics.push_back(Diagnostic{
        Severity::kInfo, "segment.sky", std::nullopt, std::nullopt,
        sky_px > 0 ? "moving camera: " + std::to_string(std::lround(100.0 * sky_px / work_px)) +
                         " % of the frame, connected to its top edge, keeps its colour: the sky "
                         "at infinity, taken as background where it shows"
                   : "moving camera: nothing at the frame's top edge keeps its colour (no sky "
                     "at infinity in view)"});
  }
  const int start = std::clamp(static_cast<int>(std::lround(start_fraction * (frame_count - 1))), 0,
                               frame_count - 1);
  const int restart =
      moving_over_texture
          ? std::max(
                params.restart_frames,
                static_cast<int>(std::lround(params.moving_restart_fraction * (frame_count - 1))))
          : params.restart_frames;
  const int turn = std::min(start + restart, frame_count - 1);
  std::vector<int> order;
  for (int t = start; t < frame_count; ++t) order.push_back(t);
  for (int t = turn - 1; t >= 0; --t) order.push_back(t);
  const auto forward_steps = static_cast<std::size_t>(frame_count - start);
  for (int t = 0; t < frame_count; ++t) {
    if (auto ok = result.masks.AppendMask(cv::Mat::zeros(height, width, CV_8UC1)); !ok) {
      return tl::unexpected<Error>(ok.error());
    }
  }
  std::deque<cv::Mat> turn_gray;  // grey working frames turn, turn + 1, ...: the way back's past
  cv::Mat turn_soft;              // frame turn's working-size mask
  const bool use_motion = params.motion_weight > 0.0 && !plate.usable;
  SetMotionParams motion_params;
  motion_params.seed = static_cast<std::uint64_t>(params.seed);
  // The grey working frame t; a frame ahead of the per-frame pass (the set motion of the pass's
  // first frames is measured against later ones) keeps its working frame for that pass.
  const auto gray_ahead = [&](int t) {
    cv::Mat& small = sampled_small[static_cast<std::size_t>(t)];
    if (small.empty()) small = work_frame(t);
    cv::Mat gray;
    cv::cvtColor(small, gray, cv::COLOR_BGR2GRAY);
    return gray;
  };
  // recent_gray[k]: the grey working frame 1 + k frames before t in the pass's direction, as far
  // as the set motion looks.
  const std::size_t keep_gray =
      use_motion ? static_cast<std::size_t>(std::end(kMotionGaps)[-1]) : 1;
  std::deque<cv::Mat> recent_gray;
  // Per frame, as its kept mask was made: whether the set motion was judged, and its median flow
  // when it was usable (0: not usable).
  std::vector<std::uint8_t> motion_judged(static_cast<std::size_t>(frame_count), 0);
  std::vector<double> motion_flow(static_cast<std::size_t>(frame_count), 0.0);
  cv::Mat grabcut_bgd;  // GrabCut's colour mixtures, carried from frame to frame
  cv::Mat grabcut_fgd;
  cv::Mat previous_soft;  // CV_32F working-size mask of the previous frame; empty if none
  for (std::size_t step = 0; step < order.size(); ++step) {
    const int t = order[step];
    const int dir = step < forward_steps ? 1 : -1;  // the pass's direction in time
    if (step == forward_steps) {
      recent_gray = turn_gray;
      previous_soft = turn_soft;
    }
    if (progress.IsCancelled()) {
      return MakeError(ErrorCode::kCancelled, "segment (classical): cancelled");
    }
    const cv::Mat frame = video.Frame(t);
    // The working frames (read-only from here on) are kept for a frame segmented again on the way
    // back, and let go otherwise.
    const bool again = dir > 0 && t < turn;
    cv::Mat& kept_small = sampled_small[static_cast<std::size_t>(t)];
    if (kept_small.empty()) kept_small = work_frame(t);
    const cv::Mat small = kept_small;
    cv::Mat& kept_ycc = sampled_ycc[static_cast<std::size_t>(t)];
    if (kept_ycc.empty()) cv::cvtColor(small, kept_ycc, cv::COLOR_BGR2YCrCb);
    const cv::Mat ycc = kept_ycc;
    if (!again) {
      kept_small.release();
      kept_ycc.release();
    }
    cv::Mat gray;
    cv::cvtColor(small, gray, cv::COLOR_BGR2GRAY);

    // 1b. A moving camera: the set's motion, against the frames on both sides (the previous in
    // the pass's direction and the next; set_motion.h CombineSetMotions), on each side further
    // apart while the set barely moves.
    SetMotion motion;
    motion_judged[static_cast<std::size_t>(t)] = 0;
    motion_flow[static_cast<std::size_t>(t)] = 0.0;
    if (use_motion) {
      const SetTexture texture = MeasureSetTexture(gray, motion_params);
      if (texture.Enough(motion_params)) {
        motion_judged[static_cast<std::size_t>(t)] = 1;
        // side -1: the frames already segmented in this pass; +1: the ones still ahead of it.
        const auto measure = [&](int side) {
          SetMotion measured;
          for (int gap : kMotionGaps) {
            cv::Mat other;
            if (side < 0 && static_cast<int>(recent_gray.size()) >= gap) {
              other = recent_gray[static_cast<std::size_t>(gap - 1)];
            } else if (side > 0 && t + dir * gap >= 0 && t + dir * gap < frame_count) {
              other = gray_ahead(t + dir * gap);
            } else {
              break;
            }
            measured =
                AnalyseSetMotion(gray, other, texture,
                                 BackwardFlow(gray, other, FlowQuality::kAccurate), motion_params);
            if (measured.usable || measured.median_set_flow_px >= motion_params.min_set_flow_px) {
              break;
            }
          }
          return measured;
        };
        motion = CombineSetMotions(measure(-1), measure(1));
        if (motion.usable) {
          motion_flow[static_cast<std::size_t>(t)] = motion.median_set_flow_px;
        }
      }
    }

    // 2. The previous mask, carried along the flow.
    cv::Mat predicted_soft;
    cv::Mat predicted;
    if (!previous_soft.empty()) {
      const cv::Mat flow = BackwardFlow(gray, recent_gray.front());
      predicted_soft = WarpWithFlow(previous_soft, flow);
      if (params.propagation_blur_px > 0.0) {
        cv::GaussianBlur(predicted_soft, predicted_soft, cv::Size(0, 0),
                         params.propagation_blur_px);
      }
      predicted = predicted_soft >= 0.5F;
      // The hard prediction (border exclusion, component selection) keeps the whole carried
      // mask; as evidence it counts only where the flow carries the grey levels.
      DistrustPropagation(predicted_soft, PhotometricError(gray, recent_gray.front(), flow),
                          params.flow_trust_error, params.flow_distrust_error);
    }

    // 1. Colour evidence; the border is background except where the subject is predicted.
    cv::Mat exclude;
    if (!predicted.empty()) cv::dilate(predicted, exclude, kernel5);
    model.LearnBackground(ycc, exclude);
    cv::Mat color_probability = model.ForegroundProbability(ycc);
    if (sky_px > 0) {
      color_probability = FuseProbabilities(color_probability,
                                            SkyForegroundProbability(plate, sky, ycc, plate_params),
                                            params.plate_weight);
    }
    if (plate.usable) {
      color_probability =
          FuseProbabilities(color_probability, PlateForegroundProbability(plate, ycc, plate_params),
                            params.plate_weight);
    }
    // The colour (with the sky and the plate) before the set motion: AdmitStillSubjectParts and
    // AdmitSubjectColorComponents judge parts by it.
    const cv::Mat color_before_motion = color_probability;
    if (motion.usable) {
      color_probability =
          FuseProbabilities(color_probability, motion.foreground_probability, params.motion_weight);
    }
    const cv::Mat fused = predicted.empty() ? color_probability
                                            : FuseProbabilities(color_probability, predicted_soft,
                                                                params.temporal_weight);

    // 3.-4. GrabCut, component selection, holes.
    cv::Mat mask = cv::Mat::zeros(work, CV_8UC1);
    if (cv::countNonZero(fused >= 0.5F) >= min_subject_px) {
      mask = RefineWithGrabCut(small, fused, predicted, params, grabcut_bgd, grabcut_fgd);
      cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, kernel3);
      mask = RemoveStaticComponents(mask, plate, ycc, plate_params);
      mask = RemoveSetComponents(mask, motion, predicted);
      // Whether a subject is carried into this frame (otherwise: a cold start).
      const bool tracking = !predicted.empty() && cv::countNonZero(predicted) > 0;
      // A cold start begins only on what moves as the subject.
      if (!tracking) {
        mask = KeepSubjectMotionComponents(mask, motion);
      }
      const cv::Mat candidates = mask;
      mask = SelectSubjectComponents(mask, predicted, selection);
      // A part of the subject that split from it (a wing the last frames lost) comes back when
      // it moves as the subject does; even a few pixels of it, which GrabCut and the carried mask
      // grow back into the lost part over the next frames (set_motion.h).
      mask |= AdmitSubjectMotionComponents(candidates, mask, motion, 1);
      // While the subject is tracked: a part of it that stands still on the set (a planted leg),
      // which its colour says is the subject and its motion says is set, stays; a part that
      // moved too fast for the carried mask (a flapping wing), joined to it through what the
      // colour calls the subject, comes back.
      if (tracking) {
        mask |= AdmitStillSubjectParts(color_before_motion, mask, motion);
        mask |=
            AdmitSubjectColorComponents(candidates, mask, predicted, color_before_motion, motion);
      }
      mask = FillHoles(mask, max_hole_px, color_probability);
      if (cv::countNonZero(mask) < min_subject_px) mask.setTo(0);
    }
    const bool found = cv::countNonZero(mask) > 0;

    // Learning over time: subject colours from the mask's interior, background from what lies
    // well outside it.
    if (found) {
      cv::Mat interior;
      cv::erode(mask, interior, kernel3);
      model.LearnForeground(ycc, interior);
      cv::Mat around;
      cv::dilate(mask, around, kernel5, cv::Point(-1, -1), 2);
      // Only pixels the colour model already calls background: a part of the subject that this
      // frame's mask missed must not be learned as background.
      model.AddInteriorBackground(ycc,
                                  (around == 0) & (color_probability < kInteriorMaxProbability));
    }

    // 5. Full resolution.
    cv::Mat full_mask = cv::Mat::zeros(height, width, CV_8UC1);
    if (found && !downscaled) {
      full_mask = mask;
    } else if (found) {
      cv::Mat soft = ToFloat(mask);
      cv::GaussianBlur(soft, soft, cv::Size(0, 0), kUpsampleBlurSigma);
      cv::Mat up;
      cv::resize(soft, up, cv::Size(width, height), 0, 0, cv::INTER_LINEAR);
      if (params.boundary_color_weight > 0.0) {
        const cv::Rect box = cv::boundingRect(up > kBandLow);
        cv::Mat full_ycc;
        cv::cvtColor(frame(box), full_ycc, cv::COLOR_BGR2YCrCb);
        const auto w = static_cast<float>(params.boundary_color_weight);
        for (int r = 0; r < box.height; ++r) {
          float* u = up.ptr<float>(box.y + r) + box.x;
          const auto* px = full_ycc.ptr<cv::Vec3b>(r);
          const float row_fraction =
              (static_cast<float>(box.y + r) + 0.5F) / static_cast<float>(height);
          for (int c = 0; c < box.width; ++c) {
            if (u[c] <= kBandLow || u[c] >= kBandHigh) continue;
            u[c] = (1.0F - w) * u[c] + w * model.ForegroundProbability(px[c], row_fraction);
          }
        }
      }
      full_mask = up >= 0.5F;
    }
    full_mask.copyTo(result.masks.Frame(t));
    recent_gray.push_front(gray);
    if (recent_gray.size() > keep_gray) recent_gray.pop_back();
    previous_soft = found ? ToFloat(mask) : cv::Mat();
    if (dir > 0 && t >= turn && turn_gray.size() < keep_gray) turn_gray.push_back(gray);
    if (dir > 0 && t == turn) turn_soft = previous_soft;
    progress.Report(static_cast<double>(step + 1) / static_cast<double>(order.size()),
                    "segmenting");
  }
  int motion_judged_frames = 0;
  int motion_frames = 0;
  double motion_flow_sum = 0.0;
  for (int t = 0; t < frame_count; ++t) {
    motion_judged_frames += motion_judged[static_cast<std::size_t>(t)];
    motion_frames += motion_flow[static_cast<std::size_t>(t)] > 0.0 ? 1 : 0;
    motion_flow_sum += motion_flow[static_cast<std::size_t>(t)];
  }
  if (use_motion && motion_judged_frames > 0) {
    std::ostringstream what;
    what.precision(1);
    what << std::fixed
         << "moving camera over a textured set: its motion told the subject from it in "
         << motion_frames << " of " << motion_judged_frames << " frames";
    if (motion_frames > 0) {
      what << " (the set moves a median " << motion_flow_sum / motion_frames
           << " working px between the frames compared)";
    }
    if (motion_frames < motion_judged_frames) {
      what << "; in the others the set barely moved or did not move as under a camera that "
              "translates without turning";
    }
    result.diagnostics.push_back(
        Diagnostic{Severity::kInfo, "segment.set-motion", std::nullopt, std::nullopt, what.str()});
  }
  if (auto ok = CheckEmptyMasks(result.masks, video.Fps(), "classical",
                                "check that the subject stands out from the background and is "
                                "not cut by the frame border, try a larger "
                                "segment.work_width_px, or the isnet backend",
                                result.diagnostics);
      !ok) {
    return tl::unexpected<Error>(ok.error());
  }
  return result;
}

}  // namespace swan::segment
