// The `isnet` segmentation backend: the ISNet salient-object model (Qin et al., "Highly Accurate
// Dichotomous Image Segmentation", ECCV 2022) run through OpenCV DNN on keyframes, with the
// mattes carried between keyframes by optical flow.
//
// Weights: packaging/get-isnet-weights.sh fetches them (MIT licence) and writes
// isnet_fp32.onnx to the first of the directories below; FindIsnetModel looks, in order, at
//   1. the `isnet_model_path` parameter (a file), when set;
//   2. $SWAN_MODEL_DIR/isnet_fp32.onnx;
//   3. ${XDG_DATA_HOME:-$HOME/.local/share}/swan-studio/models/isnet_fp32.onnx.
// The pipeline never needs the model: without it, this backend fails with instructions.
//
// Preprocessing (the model's training convention): RGB, resized to 1024 x 1024, (x - 128) / 256.
// The output is a sigmoid matte in [0, 1] (logits are passed through a sigmoid if the exported
// graph stops before it), resized back to the frame and thresholded at `threshold`.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/common/error.h"
#include "core/common/params.h"
#include "core/common/progress.h"
#include "core/model/video.h"
#include "core/segment/classical.h"

namespace swan::segment {

inline constexpr int kIsnetInputPx = 1024;
inline constexpr const char* kIsnetModelFile = "isnet_fp32.onnx";

struct IsnetParams {
  // ISNet runs on every `stride`-th frame (and the last); frames between are propagated from
  // both neighbouring keyframes with optical flow. 1: every frame (about 2.7 s each on 2 cores).
  int stride = 8;
  // An ONNX file; empty: search the default locations (see above).
  std::string model_path;
  // Matte level that separates subject from background.
  double threshold = 0.5;
  // Width of the resolution the flow between keyframes is computed at (px).
  int flow_width_px = 384;
};

const ParamTable<IsnetParams>& IsnetParamTable();

// Where FindIsnetModel looks, in order, for `configured_path` (may be empty).
[[nodiscard]] std::vector<std::filesystem::path> IsnetModelCandidates(
    const std::string& configured_path);
// The first candidate that exists; kNotFound listing the candidates and how to get the weights.
[[nodiscard]] Expected<std::filesystem::path> FindIsnetModel(const std::string& configured_path);

// A loaded network. Not thread-safe: one Matte call at a time.
class IsnetModel {
 public:
  // kNotFound if the file is missing; kCorruptData if OpenCV cannot import it (e.g. fp16
  // weights, which OpenCV 4.6 cannot read: rerun packaging/get-isnet-weights.sh).
  [[nodiscard]] static Expected<IsnetModel> Load(const std::filesystem::path& onnx_file);

  // The matte of one BGR frame, CV_32FC1 in [0, 1] at the frame's size. kInternal if the network
  // fails.
  [[nodiscard]] Expected<cv::Mat> Matte(const cv::Mat& bgr);

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_;
};

// Segments `video` with `model` on keyframes and flow in between. Errors: kInvalidArgument for
// an empty video; kInfeasible when every mask is empty; kCancelled; the model's errors.
[[nodiscard]] Expected<SegmentResult> SegmentIsnet(const Video& video, IsnetModel& model,
                                                   const IsnetParams& params,
                                                   const Progress& progress = {});

}  // namespace swan::segment
