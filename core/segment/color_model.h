// The colour models of the classical segmenter: smoothed colour histograms of the background
// (learned from the frame borders and, over time, from pixels already judged background) and of
// the subject (learned from the interior of earlier masks), combined by Bayes' rule into a
// per-pixel foreground probability.
//
// Colours are histogrammed in YCrCb with coarser luma than chroma bins, so soft shading changes
// of one surface (diffuse light, contact shadows) stay close while differently coloured surfaces
// separate. All images here are 8-bit YCrCb (cv::COLOR_BGR2YCrCb) unless stated otherwise.
#pragma once

#include <opencv2/core/mat.hpp>
#include <vector>

namespace swan::segment {

// A 3-D histogram over YCrCb with `luma_bins` x `chroma_bins` x `chroma_bins` cells whose lookups
// return a density smoothed over neighbouring cells (a 5-tap binomial kernel per axis),
// normalised so that a uniform distribution has density 1 everywhere.
//
// With `row_bands` > 1 it keeps one such histogram per horizontal band of the image (pixels are
// shared linearly between the two nearest band centres, and lookups interpolate the same way):
// the colour distribution conditioned on the image row. A sky gradient is then light near the
// horizon and blue above it, so a white bird against the blue is not explained by the white of
// the horizon. Each band is normalised on its own; a band without samples borrows the average of
// the others.
class ColorHistogram {
 public:
  // luma_bins and chroma_bins in [2, 64], row_bands in [1, 32].
  ColorHistogram(int luma_bins, int chroma_bins, int row_bands = 1);

  // Multiplies every count by `factor` (in [0, 1]): exponential forgetting.
  void Scale(double factor);
  // Adds the pixels of `ycc` (CV_8UC3) where `mask` (CV_8UC1 of the same size; empty: every
  // pixel) is non-zero, so that together they weigh `total_weight`. Nothing when none is selected.
  void AddPixels(const cv::Mat& ycc, const cv::Mat& mask, double total_weight);
  // Adds one colour with `weight` (to every band).
  void AddColor(const cv::Vec3b& ycc, double weight);
  [[nodiscard]] double TotalWeight() const { return total_; }
  [[nodiscard]] bool Empty() const { return total_ <= 0.0; }

  // Recomputes the smoothed, normalised table; call after adding and before looking up.
  void Update();
  // The smoothed density of one colour at `row_fraction` = (row + 0.5) / image height (0 for an
  // empty histogram).
  [[nodiscard]] float Density(const cv::Vec3b& ycc, float row_fraction = 0.5F) const;

 private:
  [[nodiscard]] int Index(const cv::Vec3b& ycc) const;
  // The two bands around `row_fraction` and the weight of the second.
  void Bands(float row_fraction, int& b0, int& b1, float& w1) const;

  int luma_bins_;
  int chroma_bins_;
  int row_bands_;
  int cells_;
  std::vector<double> counts_;  // row_bands_ x cells_
  std::vector<double> band_total_;
  std::vector<float> density_;
  double total_ = 0.0;
};

struct ColorModelParams {
  // Luma is binned coarser than chroma: shading and soft shadows change luma most.
  int luma_bins = 16;
  int chroma_bins = 64;
  // Horizontal bands of the background model (1: one histogram for the whole frame).
  int row_bands = 6;
  // Width of the frame border treated as background, as a fraction of the shorter image side.
  double border_fraction = 0.04;
  // Fraction of the accumulated background / subject histograms kept from frame to frame.
  double memory = 0.8;
  // Weight of a frame's interior background pixels relative to its border pixels.
  double interior_weight = 0.5;
  // Mixing weight of a uniform density into the subject model (colours the subject has not shown
  // yet stay plausible).
  double foreground_uniform = 0.3;
  // Added to the background density, so a colour never seen anywhere scores 1 / (1 + eps) before
  // a subject model exists.
  double background_epsilon = 0.05;
};

// Background and subject colour models over a frame sequence.
class ColorModel {
 public:
  explicit ColorModel(const ColorModelParams& params);

  // The border band of a width x height frame (CV_8UC1, 255 inside the band).
  [[nodiscard]] cv::Mat BorderMask(int width, int height) const;

  // Starts a frame: older background statistics fade by `memory`, then background colours are
  // learned from `ycc`'s border band minus the pixels of `exclude` (CV_8UC1 or empty; e.g. where
  // the subject is predicted to touch the border).
  void LearnBackground(const cv::Mat& ycc, const cv::Mat& exclude);
  // Adds the pixels of `interior_background` (CV_8UC1) of the same frame, at `interior_weight`
  // relative to its border: background learned over time, beyond the border.
  void AddInteriorBackground(const cv::Mat& ycc, const cv::Mat& interior_background);
  // Learns subject colours from the pixels of `subject` (CV_8UC1); older frames fade by `memory`.
  void LearnForeground(const cv::Mat& ycc, const cv::Mat& subject);
  // Seeds the subject model with colours named by the prompt (8-bit YCrCb), `weight` relative to
  // one frame's worth of subject pixels.
  void AddForegroundPrior(const std::vector<cv::Vec3b>& colors, double weight);

  // P(subject | colour) per pixel of `ycc`, CV_32FC1 in [0, 1]. Without a subject model the
  // subject density is uniform. `mask` (CV_8UC1 or empty) limits the pixels computed (others 0).
  [[nodiscard]] cv::Mat ForegroundProbability(const cv::Mat& ycc, const cv::Mat& mask = {}) const;
  // The same for one colour at `row_fraction` = (row + 0.5) / image height.
  [[nodiscard]] float ForegroundProbability(const cv::Vec3b& ycc, float row_fraction) const;

  [[nodiscard]] bool HasForegroundModel() const { return !foreground_.Empty(); }

 private:
  ColorModelParams params_;
  ColorHistogram background_;
  ColorHistogram foreground_;
};

}  // namespace swan::segment
