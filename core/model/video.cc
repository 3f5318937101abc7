#include "core/model/video.h"

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <utility>

#include "core/model/artifact_io.h"

namespace swan {
namespace fs = std::filesystem;

namespace {

constexpr char kFormat[] = "swan-video";
constexpr int kVersion = 1;
constexpr char kMetaFile[] = "video.json";
constexpr char kFramesDir[] = "frames";
// Bounds that only a corrupt file exceeds: 16K video, an hour at 240 fps, 1000 fps.
constexpr int kMaxExtentPx = 1 << 14;
constexpr int kMaxFrames = 1 << 20;
constexpr double kMaxFps = 1000.0;
// Frames take most of the work of saving and loading; the metadata the rest.
constexpr double kFramesShare = 0.98;

}  // namespace

Video::Video(int width, int height, double fps) : store_(width, height, CV_8UC3), fps_(fps) {}

double Video::DurationS() const { return fps_ > 0.0 ? FrameCount() / fps_ : 0.0; }

Expected<void> Video::AppendFrame(const cv::Mat& bgr) {
  if (auto ok = store_.CheckFrame(bgr, "video frame"); !ok) return ok;
  store_.Adopt(bgr.clone());
  return {};
}

Expected<void> Video::AppendFrame(cv::Mat&& bgr) {
  if (auto ok = store_.CheckFrame(bgr, "video frame"); !ok) return ok;
  store_.Adopt(std::move(bgr));
  return {};
}

Expected<void> SaveVideo(const Video& video, const fs::path& dir, const Progress& progress) {
  std::vector<cv::Mat> frames;
  frames.reserve(static_cast<std::size_t>(video.FrameCount()));
  for (int i = 0; i < video.FrameCount(); ++i) frames.push_back(video.Frame(i));
  if (auto ok =
          internal::SavePngSequence(frames, dir / kFramesDir, progress.Sub(0.0, kFramesShare));
      !ok) {
    return ok;
  }
  const nlohmann::json meta = {{"format", kFormat},      {"version", kVersion},
                               {"width", video.Width()}, {"height", video.Height()},
                               {"fps", video.Fps()},     {"frame_count", video.FrameCount()}};
  if (auto ok = internal::WriteJsonFile(dir / kMetaFile, meta); !ok) return ok;
  progress.Report(1.0, "video saved");
  return {};
}

Expected<Video> LoadVideo(const fs::path& dir, const Progress& progress) {
  if (auto ok = internal::RequireDirectory(dir); !ok) return tl::unexpected(ok.error());
  const fs::path meta_file = dir / kMetaFile;
  auto meta = internal::ReadJsonFile(meta_file);
  if (!meta) return tl::unexpected(meta.error());
  internal::JsonReader reader(*meta, meta_file);
  reader.ExpectFormat(kFormat, kVersion);
  const int width = reader.Int("width", 1, kMaxExtentPx);
  const int height = reader.Int("height", 1, kMaxExtentPx);
  const double fps = reader.Double("fps", 0.0, kMaxFps);
  const int frame_count = reader.Int("frame_count", 0, kMaxFrames);
  if (reader.Ok() && !(fps > 0.0)) reader.Fail("field 'fps' must be positive");
  if (auto ok = reader.Status(); !ok) return tl::unexpected(ok.error());
  progress.Report(1.0 - kFramesShare, "reading video");

  auto frames = internal::LoadPngSequence(dir / kFramesDir, frame_count, width, height, 3,
                                          progress.Sub(1.0 - kFramesShare, 1.0));
  if (!frames) return tl::unexpected(frames.error());
  Video video(width, height, fps);
  video.Reserve(frame_count);
  for (cv::Mat& frame : *frames) {
    if (auto ok = video.AppendFrame(std::move(frame)); !ok) {
      return tl::unexpected(internal::AsCorrupt(dir / kFramesDir, ok.error()));
    }
  }
  return video;
}

}  // namespace swan
