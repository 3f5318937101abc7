// The background plate of a still camera: each pixel's background colour learned over the whole
// clip, the classical segmenter's background model "over time" (classical.h).
//
// A reference video from a camera that does not move shows the set at the same pixels in every
// frame, while the subject moves over it. Per pixel, the frames are clustered by colour (a few
// running clusters, a frame joining the first whose colour it matches within the tolerance); the
// largest cluster is the background the pixel shows whenever the subject is elsewhere, and its
// share of the frames (its support) says how sure that is. A pixel that differs from a
// well-supported plate colour is then evidence for the subject, one that matches is evidence for
// the background, whatever the colours are: a cluttered, colourful set is as easy as a plain one.
//
// Only for a still camera: under a tracking camera the set slides through the picture while the
// followed subject stays, so the subject would be the stable colour. The plate checks this from
// the clip itself (whether the textured set around the frame's edges keeps its colours; a moving
// camera leaves only untextured areas such as the sky stable) and is unusable when it fails, or
// when the set is too plain to tell (the colour model alone explains a plain background).
//
// Images are 8-bit YCrCb (cv::COLOR_BGR2YCrCb) of one size.
#pragma once

#include <opencv2/core/mat.hpp>
#include <vector>

namespace swan::segment {

struct PlateParams {
  // Two colours match when every chroma difference and the luma difference (darker counts at
  // `shadow_luma_weight`: the subject's soft shadow darkens the set) are within this (8-bit).
  int tolerance = 10;
  double shadow_luma_weight = 0.4;
  // Running colour clusters per pixel.
  int clusters = 3;
  // Plate colours count as evidence from this support on, fully from `evidence_support_full`
  // (a pixel the subject covered for half the clip has a doubtful plate colour).
  double evidence_support_start = 0.5;
  double evidence_support_full = 0.9;
  // The camera is still when, in the frame's outer band (where the subject rarely is), at least
  // `min_textured_band_fraction` of the pixels are textured (a plain background needs no plate:
  // the colour model explains it) and at least `min_stable_textured_fraction` of those have a
  // plate colour supported by `still_support` of the frames or more.
  double min_textured_band_fraction = 0.03;
  double still_support = 0.7;
  double min_stable_textured_fraction = 0.8;
  // Pixels whose luma gradient (Sobel magnitude / 8, per pixel) is at least this are textured.
  double texture_gradient = 6.0;
  // A mask pixel matching a plate colour of at least `static_pixel_support` is the set; a
  // connected component is static set, not the subject, when at least
  // `static_component_fraction` of its pixels match a plate colour of at least `static_support`
  // (lower: a prop the subject passed in front of has less support).
  double static_pixel_support = 0.9;
  double static_support = 0.6;
  double static_component_fraction = 0.7;
  // The foreground evidence of a pixel at full support (probability; the match gives 1 - it).
  double evidence_probability = 0.94;
  // Under a moving camera, plate colours of at least this support connected to the frame's top
  // edge are the sky at infinity (SkyAtInfinity).
  double sky_support = 0.9;
};

struct BackgroundPlate {
  cv::Mat color;    // CV_8UC3 YCrCb
  cv::Mat support;  // CV_32FC1 in [0, 1]: share of the frames showing `color`
  int frames = 0;
  // The still-camera test's measures (PlateParams): textured share of the outer band, and the
  // share of those with a plate colour of at least still_support.
  double textured_band_fraction = 0.0;
  double stable_textured_fraction = 0.0;
  // True when the clip looks like a still camera (stable_textured_fraction is high enough) and the
  // plate may be used.
  bool usable = false;
};

// The colour distance of PlateParams (0 when equal; <= tolerance matches).
[[nodiscard]] int PlateColorDistance(const cv::Vec3b& a, const cv::Vec3b& b,
                                     double shadow_luma_weight);

// Learns the plate from `frames` (at least 3, same size, CV_8UC3 YCrCb; typically sampled evenly
// over the clip). Fewer than 3 frames give an unusable plate.
[[nodiscard]] BackgroundPlate LearnBackgroundPlate(const std::vector<cv::Mat>& frames,
                                                   const PlateParams& params);

// Per-pixel foreground probability of `ycc` against the plate (CV_32FC1): towards
// evidence_probability where the colour differs from the plate, towards 1 - it where it matches,
// both scaled by the plate's support there (0.5: no evidence). All 0.5 for an unusable plate.
[[nodiscard]] cv::Mat PlateForegroundProbability(const BackgroundPlate& plate, const cv::Mat& ycc,
                                                 const PlateParams& params);

// Under a camera that moves (translates) over a textured set, the one part of the picture that
// still keeps its colour at the same pixels is what lies at infinity: the sky, clouds and all (a
// textured sky keeps up with the camera exactly as a followed subject does, so the set's motion
// cannot tell them apart; the followed subject flaps, strides or lags the camera and does not
// keep its colours). The pixels whose plate colour has at least `sky_support`, 4-connected to the
// frame's top edge (CV_8UC1, 255); a stable patch inside the picture (the flat flank of a
// followed subject) does not reach the top edge through other stable pixels. (A plain surface
// that looks the same wherever the camera points, such as a flat ceiling, counts too: background
// either way.) An empty Mat for a plate learned from fewer than 3 frames.
[[nodiscard]] cv::Mat SkyAtInfinity(const BackgroundPlate& plate, const PlateParams& params);

// Background evidence (CV_32FC1) where the frame `ycc` shows the sky at infinity (`sky`, from
// SkyAtInfinity) with its plate colour: 1 - evidence_probability there, 0.5 elsewhere (what
// differs from the sky in front of it, such as a bird flying across, gets no evidence either way).
[[nodiscard]] cv::Mat SkyForegroundProbability(const BackgroundPlate& plate, const cv::Mat& sky,
                                               const cv::Mat& ycc, const PlateParams& params);

// `mask` (CV_8UC1) without what shows the still camera's plate: the subject moves, so a pixel or
// a component that shows the plate is the set (a colourful prop the colour model took for the
// subject). First the pixels matching a near-certain plate colour (static_pixel_support), then
// the remaining components that mostly match (static_support, static_component_fraction).
// `mask` itself for an unusable plate.
[[nodiscard]] cv::Mat RemoveStaticComponents(const cv::Mat& mask, const BackgroundPlate& plate,
                                             const cv::Mat& ycc, const PlateParams& params);

}  // namespace swan::segment
