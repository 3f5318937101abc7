#include "core/export/light_program.h"

#include <gtest/gtest.h>

#include <cmath>

namespace swan::export_ {
namespace {

// Linear fades are sampled and rounded per channel by LedTrack::ColourAt.
constexpr int kRoundingLevels = 1;

// reference §4.2: the decoded sample of drone_01 of sbjs's test-show-with-assets.skyc:
// SET_COLOR(128, 0, 0) for 5 frames, FADE_TO_GRAY(26) over 45 frames, SLEEP 489 frames, END.
const std::vector<std::uint8_t> kGoldenProgram = {0x04, 0x80, 0x00, 0x00, 0x05, 0x09,
                                                  0x1a, 0x2d, 0x02, 0xe9, 0x03, 0x00};

void ExpectColour(const LedTrack& track, double t, Rgb expected) {
  const Rgb got = track.ColourAt(t);
  for (std::size_t c = 0; c < 3; ++c) {
    EXPECT_LE(std::abs(got[c] - expected[c]), kRoundingLevels) << "t = " << t << " channel " << c;
  }
}

TEST(LightProgramTest, TheReferenceExampleDecodesToItsColoursAndTimes) {
  auto track = DecodeLightProgram(kGoldenProgram);
  ASSERT_TRUE(track) << track.error().message;
  ExpectColour(*track, 0.0, {128, 0, 0});
  ExpectColour(*track, 0.1, {128, 0, 0});    // the fade starts after 5 frames of 20 ms
  ExpectColour(*track, 0.55, {77, 13, 13});  // half-way through the 0.9 s fade
  ExpectColour(*track, 1.0, {26, 26, 26});
  ExpectColour(*track, 10.78, {26, 26, 26});  // SLEEP 489 frames = 9.78 s
  ExpectColour(*track, 60.0, {26, 26, 26});   // END: the colour stays
}

TEST(LightProgramTest, VarUintDurationsUseSevenBitGroupsLeastSignificantFirst) {
  const std::vector<LightKey> keys = {{0, {10, 20, 30}}, {489, {10, 20, 30}}, {600, {0, 0, 0}}};
  const auto bytes = EncodeLightProgram(keys);
  // SET_COLOR(10, 20, 30, 489 frames) = 04 0a 14 1e e9 03, FADE_TO_BLACK(111) = 0a 6f, END.
  const std::vector<std::uint8_t> expected = {0x04, 0x0a, 0x14, 0x1e, 0xe9, 0x03, 0x0a, 0x6f, 0x00};
  EXPECT_EQ(bytes, expected);
}

TEST(LightProgramTest, ASimplifiedTrackStaysWithinTheToleranceAfterEncoding) {
  LedTrack leds;
  for (int i = 0; i < 300; ++i) {
    const double t = i / 30.0;
    leds.keyframes.push_back(LedKeyframe{
        t, Rgb{static_cast<std::uint8_t>(127 + 120 * std::sin(t)),
               static_cast<std::uint8_t>(i % 256), static_cast<std::uint8_t>(i < 150 ? 0 : 255)}});
  }
  for (int tolerance : {1, 4, 16}) {
    const auto keys = SimplifyLedTrack(leds, 12.0, tolerance);
    ASSERT_FALSE(keys.empty());
    EXPECT_EQ(keys.front().frame, 0);
    EXPECT_EQ(keys.back().frame, 600);
    auto decoded = DecodeLightProgram(EncodeLightProgram(keys));
    ASSERT_TRUE(decoded);
    EXPECT_LE(MaxColourError(*decoded, leds, 12.0).levels, tolerance + kRoundingLevels)
        << tolerance;
    auto stock = DecodeStockLedSchedule(EncodeStockLedSchedule(keys));
    ASSERT_TRUE(stock) << stock.error().message;
    EXPECT_LE(MaxColourError(*stock, leds, 12.0).levels, tolerance + kRoundingLevels) << tolerance;
  }
  // A looser tolerance needs fewer keys.
  EXPECT_LT(SimplifyLedTrack(leds, 12.0, 16).size(), SimplifyLedTrack(leds, 12.0, 1).size());
}

TEST(LightProgramTest, AConstantColourIsOneCommand) {
  LedTrack leds;
  leds.keyframes.push_back({0.0, {5, 6, 7}});
  const auto keys = SimplifyLedTrack(leds, 300.0, 4);
  EXPECT_EQ(keys.size(), 2u);
  EXPECT_LE(EncodeLightProgram(keys).size(), 8u);
}

TEST(LightProgramTest, LoopsRepeatTheirBody) {
  // LOOP_BEGIN 3 { SET_WHITE 1 frame, SET_BLACK 1 frame } LOOP_END, END.
  const std::vector<std::uint8_t> program = {0x0c, 0x03, 0x07, 0x01, 0x06, 0x01, 0x0d, 0x00};
  auto track = DecodeLightProgram(program);
  ASSERT_TRUE(track);
  ExpectColour(*track, 0.01, {255, 255, 255});
  ExpectColour(*track, 0.03, {0, 0, 0});
  ExpectColour(*track, 0.09, {255, 255, 255});
  ExpectColour(*track, 0.2, {0, 0, 0});
}

TEST(LightProgramTest, MalformedProgramsAreCorruptData) {
  for (const std::vector<std::uint8_t>& bad : std::vector<std::vector<std::uint8_t>>{
           {0x04, 0x01}, {0x02, 0xff, 0xff, 0xff, 0xff, 0x01}, {0x0f}, {0x0d}, {0x12, 0x50}}) {
    auto track = DecodeLightProgram(bad);
    ASSERT_FALSE(track);
    EXPECT_EQ(track.error().code, ErrorCode::kCorruptData);
  }
}

TEST(StockLedScheduleTest, IsATimedListOfLedRingParameterWrites) {
  const std::vector<LightKey> keys = {{0, {0, 0, 0}}, {50, {255, 0, 0}}, {100, {255, 0, 0}}};
  const std::string text = EncodeStockLedSchedule(keys);
  EXPECT_NE(text.find("0.000,ring.effect,u8,14\n"), std::string::npos);
  EXPECT_NE(text.find("0.000,ring.fadeTime,float,1.000\n0.000,ring.fadeColor,u32,0x00FF0000\n"),
            std::string::npos)
      << text;
  EXPECT_FALSE(DecodeStockLedSchedule("t_s,param,type,value\n0.0,ring.fadeColor,u32,red\n"));
  EXPECT_FALSE(DecodeStockLedSchedule("nonsense\n"));
}

TEST(Base64Test, RoundTripsEveryLengthAndRejectsGarbage) {
  std::vector<std::uint8_t> bytes;
  for (int n = 0; n < 20; ++n) {
    auto back = Base64Decode(Base64Encode(bytes));
    ASSERT_TRUE(back);
    EXPECT_EQ(*back, bytes);
    bytes.push_back(static_cast<std::uint8_t>(n * 37));
  }
  EXPECT_EQ(Base64Encode(std::vector<std::uint8_t>{'M', 'a'}), "TWE=");
  EXPECT_FALSE(Base64Decode("TW=E"));
  EXPECT_FALSE(Base64Decode("T!=="));
}

}  // namespace
}  // namespace swan::export_
