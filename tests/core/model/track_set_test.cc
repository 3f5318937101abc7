#include "core/model/track_set.h"

#include <gtest/gtest.h>

#include <limits>

#include "core/common/atomic_file.h"
#include "core/common/npy.h"
#include "tests/core/model/model_test_util.h"
#include "tests/support/temp_dir.h"

namespace swan {
namespace {

namespace fs = std::filesystem;

constexpr int kFrames = 12;

TrackSegment Segment(int slot, int start, int length, float seed) {
  TrackSegment s;
  s.slot = slot;
  s.start_frame = start;
  for (int k = 0; k < length; ++k) {
    const auto t = static_cast<float>(k);
    s.positions_px.emplace_back(seed + 1.25F * t, 40.0F - 0.5F * t * seed);
    s.colours_rgb.push_back({static_cast<std::uint8_t>(10 * k), static_cast<std::uint8_t>(seed),
                             static_cast<std::uint8_t>(255 - k)});
  }
  return s;
}

TrackSet ThreeSegments() {
  TrackSet tracks;
  tracks.width = 64;
  tracks.height = 48;
  tracks.fps = 16.0;
  tracks.frame_count = kFrames;
  tracks.segments = {Segment(-1, 0, kFrames, 3.0F), Segment(0, 2, 4, 7.5F),
                     Segment(2, 5, 7, 20.0F)};
  return tracks;
}

void ExpectSameTracks(const TrackSet& a, const TrackSet& b) {
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  EXPECT_EQ(a.fps, b.fps);
  EXPECT_EQ(a.frame_count, b.frame_count);
  ASSERT_EQ(a.segments.size(), b.segments.size());
  for (std::size_t i = 0; i < a.segments.size(); ++i) {
    EXPECT_EQ(a.segments[i].slot, b.segments[i].slot) << "segment " << i;
    EXPECT_EQ(a.segments[i].start_frame, b.segments[i].start_frame) << "segment " << i;
    EXPECT_EQ(a.segments[i].positions_px, b.segments[i].positions_px) << "segment " << i;
    EXPECT_EQ(a.segments[i].colours_rgb, b.segments[i].colours_rgb) << "segment " << i;
  }
}

TEST(TrackSet, CountsActiveSegmentsPerFrame) {
  const TrackSet tracks = ThreeSegments();
  EXPECT_EQ(tracks.ActiveCount(0), 1);
  EXPECT_EQ(tracks.ActiveCount(2), 2);
  EXPECT_EQ(tracks.ActiveCount(5), 3);
  EXPECT_EQ(tracks.ActiveCount(6), 2);
  EXPECT_EQ(tracks.ActiveCount(kFrames), 0);
  EXPECT_EQ(tracks.EndFrame(), kFrames);
  EXPECT_EQ(tracks.PointCount(), kFrames + 4 + 7);
  EXPECT_EQ(TrackSet().EndFrame(), 0);
}

TEST(TrackSet, ValidateRejectsSegmentsOutsideTheClipOrInconsistent) {
  EXPECT_TRUE(ThreeSegments().Validate());
  TrackSet late = ThreeSegments();
  late.segments[2].start_frame = 6;
  EXPECT_FALSE(late.Validate());
  TrackSet early = ThreeSegments();
  early.segments[1].start_frame = -1;
  EXPECT_FALSE(early.Validate());
  TrackSet uneven = ThreeSegments();
  uneven.segments[0].colours_rgb.pop_back();
  EXPECT_FALSE(uneven.Validate());
  TrackSet empty = ThreeSegments();
  empty.segments[1].positions_px.clear();
  empty.segments[1].colours_rgb.clear();
  EXPECT_FALSE(empty.Validate());
  TrackSet nan = ThreeSegments();
  nan.segments[1].positions_px[2].x() = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(nan.Validate());
}

TEST(TrackSet, RoundTripsThroughItsArtifactDirectory) {
  testing::TempDir dir;
  const TrackSet tracks = ThreeSegments();
  ASSERT_TRUE(SaveTrackSet(tracks, dir.Path()));
  auto positions = ReadNpy<float>(dir / "positions.npy");
  ASSERT_TRUE(positions);
  EXPECT_EQ(positions->shape, (std::vector<std::int64_t>{tracks.PointCount(), 2}));
  auto loaded = LoadTrackSet(dir.Path());
  ASSERT_TRUE(loaded) << loaded.error().message;
  ExpectSameTracks(*loaded, tracks);
}

TEST(TrackSet, RoundTripsAnEmptySet) {
  testing::TempDir dir;
  TrackSet tracks = ThreeSegments();
  tracks.segments.clear();
  ASSERT_TRUE(SaveTrackSet(tracks, dir.Path()));
  auto loaded = LoadTrackSet(dir.Path());
  ASSERT_TRUE(loaded) << loaded.error().message;
  ExpectSameTracks(*loaded, tracks);
}

TEST(TrackSet, RefusesToSaveAnInvalidSet) {
  testing::TempDir dir;
  TrackSet tracks = ThreeSegments();
  tracks.segments[0].start_frame = 1;
  EXPECT_TRUE(testing::FailsWith(SaveTrackSet(tracks, dir.Path()), ErrorCode::kInvalidArgument,
                                 "segment 0"));
}

TEST(TrackSet, RejectsATruncatedArrayNamingIt) {
  testing::TempDir dir;
  ASSERT_TRUE(SaveTrackSet(ThreeSegments(), dir.Path()));
  testing::TruncateFile(dir / "positions.npy", 0.9);
  EXPECT_TRUE(testing::IsCorruptNaming(LoadTrackSet(dir.Path()), "positions.npy"));
}

TEST(TrackSet, RejectsArraysThatDisagreeWithTheMetadata) {
  testing::TempDir dir;
  ASSERT_TRUE(SaveTrackSet(ThreeSegments(), dir.Path()));
  ASSERT_TRUE(WriteNpy(dir / "segment_length.npy", NpyArray<std::int32_t>{{3}, {12, 4, 6}}));
  EXPECT_TRUE(testing::IsCorruptNaming(LoadTrackSet(dir.Path()), "segment_length.npy"));

  ASSERT_TRUE(SaveTrackSet(ThreeSegments(), dir.Path()));
  ASSERT_TRUE(WriteNpy(dir / "segment_start.npy", NpyArray<std::int32_t>{{3}, {0, 2, 9}}));
  EXPECT_TRUE(testing::IsCorruptNaming(LoadTrackSet(dir.Path()), "segment_start.npy"));

  ASSERT_TRUE(SaveTrackSet(ThreeSegments(), dir.Path()));
  ASSERT_TRUE(WriteNpy(dir / "colours.npy", NpyArray<float>{{23, 3}, std::vector<float>(69)}));
  EXPECT_TRUE(testing::IsCorruptNaming(LoadTrackSet(dir.Path()), "colours.npy"));

  ASSERT_TRUE(SaveTrackSet(ThreeSegments(), dir.Path()));
  ASSERT_TRUE(WriteNpy(dir / "segment_slot.npy", NpyArray<std::int32_t>{{2}, {0, 1}}));
  EXPECT_TRUE(testing::IsCorruptNaming(LoadTrackSet(dir.Path()), "segment_slot.npy"));
}

TEST(TrackSet, RejectsCorruptMetadataNamingTheFile) {
  testing::TempDir dir;
  ASSERT_TRUE(SaveTrackSet(ThreeSegments(), dir.Path()));
  testing::TruncateFile(dir / "tracks.json", 0.5);
  EXPECT_TRUE(testing::IsCorruptNaming(LoadTrackSet(dir.Path()), "tracks.json"));
  fs::remove(dir / "tracks.json");
  EXPECT_TRUE(testing::FailsWith(LoadTrackSet(dir.Path()), ErrorCode::kNotFound, "tracks.json"));
}

}  // namespace
}  // namespace swan
