// Image comparison for snapshot tests (DESIGN.md §7): a rendered image matches its reference when
// it has the same size and type and at most a given fraction of pixels differ by more than a
// per-channel tolerance. Small differences between GL drivers (edge antialiasing, rounding of
// glow falloff) stay inside the defaults; a moved, missing or recoloured drone, a changed sky or
// a flipped image does not.
//
// References are PNG files committed under tests/data/snapshots/. To regenerate them after an
// intended change in the picture, run the snapshot tests with SWAN_UPDATE_SNAPSHOTS=1, e.g.
//   SWAN_UPDATE_SNAPSHOTS=1 build/dev/tests/render/swan_render_gl_tests --gtest_filter='*Snapshot*'
// which (over)writes every reference the run compares against and passes; then look at the new
// PNGs and commit them.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/core/mat.hpp>

namespace swan::testing {

// A channel may differ by this many 8-bit levels before its pixel counts as different.
inline constexpr int kSnapshotChannelTolerance = 16;
// At most this fraction of the pixels may differ (0.5 %: a few glow rims, never a drone).
inline constexpr double kSnapshotMaxDifferingFraction = 0.005;
// The environment variable that turns comparisons into reference updates.
inline constexpr const char* kUpdateSnapshotsEnvVar = "SWAN_UPDATE_SNAPSHOTS";

struct ImageTolerance {
  int channel_levels = kSnapshotChannelTolerance;
  double max_differing_fraction = kSnapshotMaxDifferingFraction;
};

struct ImageDifference {
  bool comparable = false;   // same size and type
  int differing_pixels = 0;  // pixels with a channel beyond the tolerance
  double differing_fraction = 0.0;
  int max_channel_difference = 0;
  // Visualisation (CV_8UC3, when comparable): the expected image dimmed to a quarter, with
  // differing pixels in red, brighter for larger differences.
  cv::Mat visual;
};

// Compares two 8-bit images of 1 to 4 channels.
ImageDifference CompareImages(const cv::Mat& actual, const cv::Mat& expected,
                              int channel_levels = kSnapshotChannelTolerance);

// Compares `actual` (8-bit BGR) with the PNG `reference`. On a mismatch (or a missing or
// unreadable reference) writes `failure_dir`/<stem>.actual.png and, when comparable,
// <stem>.diff.png, and fails with their paths and the numbers. With SWAN_UPDATE_SNAPSHOTS=1 it
// writes `actual` to `reference` instead and succeeds.
::testing::AssertionResult MatchesSnapshot(const cv::Mat& actual,
                                           const std::filesystem::path& reference,
                                           const std::filesystem::path& failure_dir,
                                           const ImageTolerance& tolerance = {});

}  // namespace swan::testing
