#include "core/model/mask_sequence.h"

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/model/artifact_io.h"

namespace swan {
namespace fs = std::filesystem;

namespace {

constexpr char kFormat[] = "swan-masks";
constexpr int kVersion = 1;
constexpr char kMetaFile[] = "masks.json";
constexpr char kMasksDir[] = "masks";
constexpr int kMaxExtentPx = 1 << 14;
constexpr int kMaxFrames = 1 << 20;
constexpr double kMasksShare = 0.98;
// Masks are 0/255; anything brighter than mid-grey counts as subject (resampled or hand-edited
// masks have intermediate values at their edges).
constexpr double kBinaryThreshold = 127.0;

cv::Mat Binarise(const cv::Mat& mask) {
  cv::Mat binary;
  cv::threshold(mask, binary, kBinaryThreshold, 255.0, cv::THRESH_BINARY);
  return binary;
}

}  // namespace

MaskSequence::MaskSequence(int width, int height) : store_(width, height, CV_8UC1) {}

Expected<void> MaskSequence::AppendMask(const cv::Mat& mask) {
  if (auto ok = store_.CheckFrame(mask, "mask"); !ok) return ok;
  store_.Adopt(Binarise(mask));
  return {};
}

int MaskSequence::Area(int i) const { return cv::countNonZero(store_.Frame(i)); }

Expected<void> SaveMaskSequence(const MaskSequence& masks, const fs::path& dir,
                                const Progress& progress) {
  std::vector<cv::Mat> frames;
  frames.reserve(static_cast<std::size_t>(masks.FrameCount()));
  for (int i = 0; i < masks.FrameCount(); ++i) frames.push_back(masks.Frame(i));
  if (auto ok = internal::SavePngSequence(frames, dir / kMasksDir, progress.Sub(0.0, kMasksShare));
      !ok) {
    return ok;
  }
  const nlohmann::json meta = {{"format", kFormat},
                               {"version", kVersion},
                               {"width", masks.Width()},
                               {"height", masks.Height()},
                               {"frame_count", masks.FrameCount()}};
  if (auto ok = internal::WriteJsonFile(dir / kMetaFile, meta); !ok) return ok;
  progress.Report(1.0, "masks saved");
  return {};
}

Expected<MaskSequence> LoadMaskSequence(const fs::path& dir, const Progress& progress) {
  if (auto ok = internal::RequireDirectory(dir); !ok) return tl::unexpected(ok.error());
  const fs::path meta_file = dir / kMetaFile;
  auto meta = internal::ReadJsonFile(meta_file);
  if (!meta) return tl::unexpected(meta.error());
  internal::JsonReader reader(*meta, meta_file);
  reader.ExpectFormat(kFormat, kVersion);
  const int width = reader.Int("width", 1, kMaxExtentPx);
  const int height = reader.Int("height", 1, kMaxExtentPx);
  const int frame_count = reader.Int("frame_count", 0, kMaxFrames);
  if (auto ok = reader.Status(); !ok) return tl::unexpected(ok.error());
  progress.Report(1.0 - kMasksShare, "reading masks");

  auto frames = internal::LoadPngSequence(dir / kMasksDir, frame_count, width, height, 1,
                                          progress.Sub(1.0 - kMasksShare, 1.0));
  if (!frames) return tl::unexpected(frames.error());
  MaskSequence masks(width, height);
  masks.Reserve(frame_count);
  for (const cv::Mat& frame : *frames) {
    if (auto ok = masks.AppendMask(frame); !ok) {
      return tl::unexpected(internal::AsCorrupt(dir / kMasksDir, ok.error()));
    }
  }
  return masks;
}

}  // namespace swan
