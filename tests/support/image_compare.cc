#include "tests/support/image_compare.h"

#include <cstdlib>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <system_error>

namespace swan::testing {
namespace fs = std::filesystem;

ImageDifference CompareImages(const cv::Mat& actual, const cv::Mat& expected, int channel_levels) {
  ImageDifference result;
  if (actual.size() != expected.size() || actual.type() != expected.type() ||
      actual.depth() != CV_8U || actual.empty()) {
    return result;
  }
  result.comparable = true;
  cv::Mat difference;
  cv::absdiff(actual, expected, difference);
  // The largest channel difference per pixel.
  cv::Mat per_pixel = difference.reshape(1, static_cast<int>(difference.total()));
  cv::Mat worst;
  cv::reduce(per_pixel, worst, 1, cv::REDUCE_MAX);
  worst = worst.reshape(1, actual.rows);
  double max_value = 0.0;
  cv::minMaxLoc(worst, nullptr, &max_value);
  result.max_channel_difference = static_cast<int>(max_value);
  const cv::Mat differing = worst > channel_levels;
  result.differing_pixels = cv::countNonZero(differing);
  result.differing_fraction =
      static_cast<double>(result.differing_pixels) / static_cast<double>(actual.total());

  cv::Mat base;
  if (expected.channels() == 3) {
    base = expected.clone();
  } else {
    cv::Mat channels[3];
    cv::Mat grey;
    cv::extractChannel(expected, grey, 0);
    channels[0] = channels[1] = channels[2] = grey;
    cv::merge(channels, 3, base);
  }
  base *= 0.25;
  cv::Mat red(actual.size(), CV_8UC3, cv::Scalar(0, 0, 0));
  cv::Mat zero = cv::Mat::zeros(actual.size(), CV_8UC1);
  cv::Mat emphasis;
  worst.convertTo(emphasis, CV_8U, 1.0, 96.0);
  cv::Mat planes[3] = {zero, zero, emphasis};
  cv::merge(planes, 3, red);
  red.copyTo(base, differing);
  result.visual = base;
  return result;
}

::testing::AssertionResult MatchesSnapshot(const cv::Mat& actual, const fs::path& reference,
                                           const fs::path& failure_dir,
                                           const ImageTolerance& tolerance) {
  const char* update = std::getenv(kUpdateSnapshotsEnvVar);
  if (update != nullptr && std::string(update) == "1") {
    std::error_code ec;
    fs::create_directories(reference.parent_path(), ec);
    if (!cv::imwrite(reference.string(), actual)) {
      return ::testing::AssertionFailure() << "could not write the reference " << reference;
    }
    return ::testing::AssertionSuccess() << "updated " << reference;
  }

  const cv::Mat expected = cv::imread(reference.string(), cv::IMREAD_COLOR);
  ImageDifference difference;
  if (!expected.empty()) difference = CompareImages(actual, expected, tolerance.channel_levels);
  if (difference.comparable && difference.differing_fraction <= tolerance.max_differing_fraction) {
    return ::testing::AssertionSuccess();
  }

  std::error_code ec;
  fs::create_directories(failure_dir, ec);
  const std::string stem = reference.stem().string();
  const fs::path actual_file = failure_dir / (stem + ".actual.png");
  const fs::path diff_file = failure_dir / (stem + ".diff.png");
  cv::imwrite(actual_file.string(), actual);
  auto failure = ::testing::AssertionFailure();
  if (expected.empty()) {
    failure << "the reference " << reference << " is missing or unreadable";
  } else if (!difference.comparable) {
    failure << "the image is " << actual.cols << "x" << actual.rows << " (type " << actual.type()
            << ") but the reference " << reference << " is " << expected.cols << "x"
            << expected.rows << " (type " << expected.type() << ")";
  } else {
    cv::imwrite(diff_file.string(), difference.visual);
    failure << difference.differing_pixels << " pixels (" << 100.0 * difference.differing_fraction
            << " %, allowed " << 100.0 * tolerance.max_differing_fraction << " %) differ from "
            << reference << " by more than " << tolerance.channel_levels
            << " levels (largest difference " << difference.max_channel_difference
            << "); diff image: " << diff_file;
  }
  failure << "; actual image: " << actual_file << ". If the change is intended, rerun with "
          << kUpdateSnapshotsEnvVar << "=1 and commit the new reference.";
  return failure;
}

}  // namespace swan::testing
