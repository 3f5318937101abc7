// A small generated clip for the segmentation tests: a vertical sky-to-ground gradient with
// fine texture, and a two-coloured ellipse (the subject) that moves and changes size, absent from
// the first `absent_frames` frames (it "breaches" afterwards). Ground truth is the ellipse.
#pragma once

#include <cmath>
#include <cstdint>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/common/rng.h"
#include "core/model/mask_sequence.h"
#include "core/model/video.h"

namespace swan::segment::testing {

struct SyntheticClip {
  Video video;
  MaskSequence truth;
};

// A textured set (BGR): `block` px squares of random colours, channel k uniform in
// [lo[k], lo[k] + span[k]), with one per-pixel noise in [-noise, noise] added to every channel.
inline cv::Mat BlockTexture(int width, int height, int block, const cv::Vec3i& lo,
                            const cv::Vec3i& span, int noise, std::uint64_t seed) {
  Rng rng(seed);
  cv::Mat out(height, width, CV_8UC3);
  for (int by = 0; by < height; by += block) {
    for (int bx = 0; bx < width; bx += block) {
      cv::Scalar color;
      // The last channel is drawn first (the order these sets have always been drawn in).
      for (int ch = 2; ch >= 0; --ch) {
        color[ch] = static_cast<double>(
            lo[ch] + static_cast<int>(rng.NextU64() % static_cast<std::uint64_t>(span[ch])));
      }
      cv::rectangle(out, cv::Rect(bx, by, block, block), color, cv::FILLED);
    }
  }
  for (int r = 0; r < height; ++r) {
    for (int c = 0; c < width; ++c) {
      const int n =
          static_cast<int>(rng.NextU64() % static_cast<std::uint64_t>(2 * noise + 1)) - noise;
      auto& px = out.at<cv::Vec3b>(r, c);
      for (int ch = 0; ch < 3; ++ch) px[ch] = cv::saturate_cast<std::uint8_t>(px[ch] + n);
    }
  }
  return out;
}

inline SyntheticClip MakeSyntheticClip(int width, int height, int frames, int absent_frames,
                                       std::uint64_t seed = 7) {
  SyntheticClip clip{Video(width, height, 16.0), MaskSequence(width, height)};
  Rng rng(seed);
  cv::Mat noise(height, width, CV_8SC1);
  for (int r = 0; r < height; ++r) {
    for (int c = 0; c < width; ++c) {
      noise.at<std::int8_t>(r, c) =
          static_cast<std::int8_t>(static_cast<int>(rng.NextU64() % 9) - 4);
    }
  }
  for (int t = 0; t < frames; ++t) {
    cv::Mat frame(height, width, CV_8UC3);
    const int horizon = height * 3 / 5;
    for (int r = 0; r < height; ++r) {
      const double s = static_cast<double>(r) / height;
      const cv::Vec3b sky(static_cast<std::uint8_t>(230 - 40 * s),
                          static_cast<std::uint8_t>(190 - 10 * s),
                          static_cast<std::uint8_t>(140 + 60 * s));
      const cv::Vec3b ground(110, 130, 140);
      for (int c = 0; c < width; ++c) {
        const cv::Vec3b base = r < horizon ? sky : ground;
        const int n = noise.at<std::int8_t>(r, c);
        frame.at<cv::Vec3b>(r, c) = cv::Vec3b(cv::saturate_cast<std::uint8_t>(base[0] + n),
                                              cv::saturate_cast<std::uint8_t>(base[1] + n),
                                              cv::saturate_cast<std::uint8_t>(base[2] + n));
      }
    }
    cv::Mat mask = cv::Mat::zeros(height, width, CV_8UC1);
    if (t >= absent_frames) {
      const double phase = static_cast<double>(t - absent_frames);
      const cv::Point centre(static_cast<int>(width * (0.4 + 0.02 * phase)),
                             static_cast<int>(height * 0.5));
      const cv::Size axes(static_cast<int>(width * (0.14 + 0.004 * phase)),
                          static_cast<int>(height * 0.2));
      cv::ellipse(mask, centre, axes, 10.0 * phase, 0, 360, cv::Scalar(255), cv::FILLED);
      cv::Mat upper = mask.clone();
      upper.rowRange(centre.y, height).setTo(0);
      frame.setTo(cv::Scalar(40, 60, 200), mask);    // red body
      frame.setTo(cv::Scalar(30, 140, 230), upper);  // orange back
    }
    (void)clip.video.AppendFrame(frame);
    (void)clip.truth.AppendMask(mask);
  }
  return clip;
}

}  // namespace swan::segment::testing
