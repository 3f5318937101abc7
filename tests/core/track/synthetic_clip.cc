#include "tests/core/track/synthetic_clip.h"

#include <opencv2/imgproc.hpp>

#include "core/common/rng.h"

namespace swan::track::testing {

BlobClip MakeBlobClip(const BlobClipSpec& spec) {
  // A texture with strong gradients at every scale the flow needs: blurred noise, stretched.
  const int tw = spec.width * 2;
  const int th = spec.height * 2;
  cv::Mat noise(th, tw, CV_32FC3);
  Rng rng(spec.seed);
  for (int r = 0; r < th; ++r) {
    for (int c = 0; c < tw; ++c) {
      noise.at<cv::Vec3f>(r, c) =
          cv::Vec3f(static_cast<float>(rng.Uniform01()), static_cast<float>(rng.Uniform01()),
                    static_cast<float>(rng.Uniform01()));
    }
  }
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 1.5);
  cv::Mat texture;
  cv::normalize(noise, noise, 0.0, 255.0, cv::NORM_MINMAX);
  noise.convertTo(texture, CV_8UC3);

  BlobClip clip{Video(spec.width, spec.height, spec.fps), MaskSequence(spec.width, spec.height)};
  // Texture point q is at q + offset + f * velocity, offset centring the texture on the blob.
  const Eigen::Vector2f offset = spec.start_centre - Eigen::Vector2f(tw / 2.0F, th / 2.0F);
  float scale = 1.0F;
  for (int f = 0; f < spec.frames; ++f) {
    const Eigen::Vector2f shift = offset + static_cast<float>(f) * spec.velocity;
    const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, shift.x(), 0, 1, shift.y());
    cv::Mat moved;
    cv::warpAffine(texture, moved, m, cv::Size(spec.width, spec.height), cv::INTER_LINEAR,
                   cv::BORDER_REFLECT);
    const Eigen::Vector2f centre = spec.start_centre + static_cast<float>(f) * spec.velocity;
    cv::Mat mask = cv::Mat::zeros(spec.height, spec.width, CV_8UC1);
    // Ellipse in pixel-centre coordinates: pixel (c, r) is inside when its centre is.
    for (int r = 0; r < spec.height; ++r) {
      for (int c = 0; c < spec.width; ++c) {
        const float dx = (static_cast<float>(c) + 0.5F - centre.x()) / (spec.radii.x() * scale);
        const float dy = (static_cast<float>(r) + 0.5F - centre.y()) / (spec.radii.y() * scale);
        if (dx * dx + dy * dy <= 1.0F) mask.at<std::uint8_t>(r, c) = 255;
      }
    }
    cv::Mat frame(spec.height, spec.width, CV_8UC3, cv::Scalar(128, 128, 128));
    moved.copyTo(frame, mask);
    (void)clip.video.AppendFrame(frame);
    (void)clip.masks.AppendMask(mask);
    scale *= spec.growth_per_frame;
  }
  return clip;
}

}  // namespace swan::track::testing
