#include "core/model/track_set.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "core/model/artifact_io.h"

namespace swan {
namespace fs = std::filesystem;

namespace {

constexpr char kFormat[] = "swan-tracks";
constexpr int kVersion = 1;
constexpr char kMetaFile[] = "tracks.json";
constexpr char kSlotFile[] = "segment_slot.npy";
constexpr char kStartFile[] = "segment_start.npy";
constexpr char kLengthFile[] = "segment_length.npy";
constexpr char kPositionsFile[] = "positions.npy";
constexpr char kColoursFile[] = "colours.npy";
constexpr int kMaxExtentPx = 1 << 14;
constexpr int kMaxFrames = 1 << 20;
constexpr double kMaxFps = 1000.0;
// Loading reports progress in four steps: metadata, segment arrays, positions, colours.
constexpr double kLoadSteps = 4.0;

std::string SegmentName(std::size_t index) { return "segment " + std::to_string(index); }

}  // namespace

int TrackSet::ActiveCount(int frame) const {
  return static_cast<int>(
      std::count_if(segments.begin(), segments.end(),
                    [frame](const TrackSegment& s) { return s.IsActive(frame); }));
}

int TrackSet::EndFrame() const {
  int end = 0;
  for (const TrackSegment& segment : segments) end = std::max(end, segment.EndFrame());
  return end;
}

std::int64_t TrackSet::PointCount() const {
  std::int64_t count = 0;
  for (const TrackSegment& segment : segments) count += segment.Length();
  return count;
}

Expected<void> TrackSet::Validate() const {
  auto fail = [](std::string message) {
    return MakeError(ErrorCode::kInvalidArgument, std::move(message));
  };
  if (width <= 0 || height <= 0) {
    return fail("the track set's image size " + std::to_string(width) + "x" +
                std::to_string(height) + " is not positive");
  }
  if (!std::isfinite(fps) || fps <= 0.0) return fail("the track set's fps is not positive");
  if (frame_count < 0) return fail("the track set's frame count is negative");
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const TrackSegment& s = segments[i];
    if (s.positions_px.empty()) return fail(SegmentName(i) + " has no positions");
    if (s.colours_rgb.size() != s.positions_px.size()) {
      return fail(SegmentName(i) + " has " + std::to_string(s.positions_px.size()) +
                  " positions but " + std::to_string(s.colours_rgb.size()) + " colours");
    }
    if (s.slot < -1) return fail(SegmentName(i) + " has slot " + std::to_string(s.slot));
    // Compared in 64 bits: start_frame + length may exceed int for corrupt input.
    if (s.start_frame < 0 || static_cast<std::int64_t>(s.start_frame) + s.Length() > frame_count) {
      return fail(SegmentName(i) + " covers frames [" + std::to_string(s.start_frame) + ", " +
                  std::to_string(static_cast<std::int64_t>(s.start_frame) + s.Length()) +
                  "), outside the clip's " + std::to_string(frame_count) + " frames");
    }
    for (std::size_t k = 0; k < s.positions_px.size(); ++k) {
      if (!s.positions_px[k].allFinite()) {
        return fail(SegmentName(i) + " has a non-finite position at frame " +
                    std::to_string(s.start_frame + static_cast<int>(k)));
      }
    }
  }
  return {};
}

Expected<void> SaveTrackSet(const TrackSet& tracks, const fs::path& dir, const Progress& progress) {
  if (auto ok = tracks.Validate(); !ok) {
    return tl::unexpected(ok.error().WithContext("cannot save tracks to '" + dir.string() + "'"));
  }
  const auto segment_count = static_cast<std::int64_t>(tracks.segments.size());
  const std::int64_t point_count = tracks.PointCount();
  NpyArray<std::int32_t> slots{{segment_count}, {}};
  NpyArray<std::int32_t> starts{{segment_count}, {}};
  NpyArray<std::int32_t> lengths{{segment_count}, {}};
  NpyArray<float> positions{{point_count, 2}, {}};
  NpyArray<std::uint8_t> colours{{point_count, 3}, {}};
  positions.data.reserve(static_cast<std::size_t>(point_count) * 2);
  colours.data.reserve(static_cast<std::size_t>(point_count) * 3);
  for (const TrackSegment& s : tracks.segments) {
    slots.data.push_back(s.slot);
    starts.data.push_back(s.start_frame);
    lengths.data.push_back(s.Length());
    for (const Eigen::Vector2f& p : s.positions_px) {
      positions.data.push_back(p.x());
      positions.data.push_back(p.y());
    }
    for (const auto& c : s.colours_rgb) colours.data.insert(colours.data.end(), c.begin(), c.end());
  }

  const nlohmann::json meta = {{"format", kFormat},
                               {"version", kVersion},
                               {"width", tracks.width},
                               {"height", tracks.height},
                               {"fps", tracks.fps},
                               {"frame_count", tracks.frame_count},
                               {"segment_count", segment_count},
                               {"point_count", point_count}};
  return internal::RunSteps({
                                [&] { return WriteNpy(dir / kSlotFile, slots); },
                                [&] { return WriteNpy(dir / kStartFile, starts); },
                                [&] { return WriteNpy(dir / kLengthFile, lengths); },
                                [&] { return WriteNpy(dir / kPositionsFile, positions); },
                                [&] { return WriteNpy(dir / kColoursFile, colours); },
                                [&] { return internal::WriteJsonFile(dir / kMetaFile, meta); },
                            },
                            progress, "writing tracks");
}

Expected<TrackSet> LoadTrackSet(const fs::path& dir, const Progress& progress) {
  if (auto ok = internal::RequireDirectory(dir); !ok) return tl::unexpected(ok.error());
  const fs::path meta_file = dir / kMetaFile;
  auto meta = internal::ReadJsonFile(meta_file);
  if (!meta) return tl::unexpected(meta.error());
  internal::JsonReader reader(*meta, meta_file);
  reader.ExpectFormat(kFormat, kVersion);
  TrackSet tracks;
  tracks.width = reader.Int("width", 1, kMaxExtentPx);
  tracks.height = reader.Int("height", 1, kMaxExtentPx);
  tracks.fps = reader.Double("fps", 0.0, kMaxFps);
  tracks.frame_count = reader.Int("frame_count", 0, kMaxFrames);
  const std::int64_t segment_count =
      reader.Int64("segment_count", 0, std::numeric_limits<std::int32_t>::max());
  const std::int64_t point_count =
      reader.Int64("point_count", 0, std::numeric_limits<std::int64_t>::max() / 4);
  if (auto ok = reader.Status(); !ok) return tl::unexpected(ok.error());

  int step = 0;
  auto advance = [&]() -> Expected<void> {
    progress.Report(++step / kLoadSteps, "reading tracks");
    return internal::CheckCancelled(progress);
  };
  if (auto ok = advance(); !ok) return tl::unexpected(ok.error());
  auto slots = internal::ReadNpyShaped<std::int32_t>(dir / kSlotFile, {segment_count});
  if (!slots) return tl::unexpected(slots.error());
  auto starts = internal::ReadNpyShaped<std::int32_t>(dir / kStartFile, {segment_count});
  if (!starts) return tl::unexpected(starts.error());
  auto lengths = internal::ReadNpyShaped<std::int32_t>(dir / kLengthFile, {segment_count});
  if (!lengths) return tl::unexpected(lengths.error());
  if (auto ok = advance(); !ok) return tl::unexpected(ok.error());
  std::int64_t length_sum = 0;
  for (std::size_t i = 0; i < lengths->data.size(); ++i) {
    if (lengths->data[i] < 1) {
      return tl::unexpected(internal::CorruptFile(
          dir / kLengthFile, SegmentName(i) + " has length " + std::to_string(lengths->data[i])));
    }
    length_sum += lengths->data[i];
  }
  if (length_sum != point_count) {
    return tl::unexpected(internal::CorruptFile(
        dir / kLengthFile, "the lengths add up to " + std::to_string(length_sum) +
                               " points but tracks.json says " + std::to_string(point_count)));
  }
  auto positions = internal::ReadNpyShaped<float>(dir / kPositionsFile, {point_count, 2});
  if (!positions) return tl::unexpected(positions.error());
  if (auto ok = advance(); !ok) return tl::unexpected(ok.error());
  auto colours = internal::ReadNpyShaped<std::uint8_t>(dir / kColoursFile, {point_count, 3});
  if (!colours) return tl::unexpected(colours.error());
  if (auto ok = advance(); !ok) return tl::unexpected(ok.error());

  for (std::size_t i = 0; i < starts->data.size(); ++i) {
    const std::int64_t end = static_cast<std::int64_t>(starts->data[i]) + lengths->data[i];
    if (starts->data[i] < 0 || end > tracks.frame_count) {
      return tl::unexpected(internal::CorruptFile(
          dir / kStartFile, SegmentName(i) + " covers frames [" + std::to_string(starts->data[i]) +
                                ", " + std::to_string(end) + "), outside the clip's " +
                                std::to_string(tracks.frame_count) + " frames"));
    }
    if (slots->data[i] < -1) {
      return tl::unexpected(internal::CorruptFile(
          dir / kSlotFile, SegmentName(i) + " has slot " + std::to_string(slots->data[i])));
    }
  }
  const auto non_finite = std::find_if(positions->data.begin(), positions->data.end(),
                                       [](float v) { return !std::isfinite(v); });
  if (non_finite != positions->data.end()) {
    return tl::unexpected(internal::CorruptFile(
        dir / kPositionsFile, "point " +
                                  std::to_string((non_finite - positions->data.begin()) / 2) +
                                  " has a non-finite coordinate"));
  }

  tracks.segments.resize(static_cast<std::size_t>(segment_count));
  std::size_t point = 0;
  for (std::size_t i = 0; i < tracks.segments.size(); ++i) {
    TrackSegment& s = tracks.segments[i];
    s.slot = slots->data[i];
    s.start_frame = starts->data[i];
    const auto length = static_cast<std::size_t>(lengths->data[i]);
    s.positions_px.resize(length);
    s.colours_rgb.resize(length);
    for (std::size_t k = 0; k < length; ++k, ++point) {
      s.positions_px[k] = {positions->data[2 * point], positions->data[2 * point + 1]};
      for (std::size_t c = 0; c < 3; ++c) s.colours_rgb[k][c] = colours->data[3 * point + c];
    }
  }
  if (auto ok = tracks.Validate(); !ok) {
    return tl::unexpected(internal::AsCorrupt(meta_file, ok.error()));
  }
  progress.Report(1.0, "tracks loaded");
  return tracks;
}

}  // namespace swan
