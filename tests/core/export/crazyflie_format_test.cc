#include "core/export/crazyflie_format.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace swan::export_ {
namespace {

// Float32 evaluation of metre-scale positions.
constexpr float kFloatToleranceM = 1e-5f;

// reference/crazyflie-skybrush-formats.md §3.2, test vector of
// sbsrv:test/test_crazyflie_trajectory.py test_encoding_of_bezier_control_points.
const std::vector<std::uint8_t> kGoldenCompressed = {
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,                    // start point
    0x20, 0x40, 0x1f, 0x00, 0x00, 0x40, 0x1f, 0x40, 0x1f,              // z cubic
    0x08, 0x40, 0x1f, 0x00, 0x00, 0x70, 0x17, 0x70, 0x17,              // y cubic
    0x02, 0x40, 0x1f, 0x00, 0x00, 0xb8, 0x0b, 0xb8, 0x0b,              // x cubic
    0x28, 0x40, 0x1f, 0x70, 0x17, 0x00, 0x00, 0x00, 0x00, 0x40, 0x1f,  // y, z cubic
    0x00, 0x00, 0x00, 0x00,                                            // rest of z
    0x00, 0x00, 0x00};                                                 // terminator

CompressedTrajectory GoldenTrajectory() {
  // Points [t, end, control] of the test vector, in millimetres.
  CompressedTrajectory t;
  const auto seg = [](std::vector<std::int16_t> x, std::vector<std::int16_t> y,
                      std::vector<std::int16_t> z) {
    CompressedSegment s;
    s.duration_ms = 8000;
    s.points = {std::move(x), std::move(y), std::move(z), {}};
    return s;
  };
  t.segments.push_back(seg({}, {}, {0, 8000, 8000}));
  t.segments.push_back(seg({}, {0, 6000, 6000}, {}));
  t.segments.push_back(seg({0, 3000, 3000}, {}, {}));
  t.segments.push_back(seg({}, {6000, 0, 0}, {8000, 0, 0}));
  return t;
}

TEST(CrazyflieCompressedTest, EncodesTheReferenceBezierExampleByteForByte) {
  auto bytes = EncodeCompressed(GoldenTrajectory());
  ASSERT_TRUE(bytes) << bytes.error().message;
  EXPECT_EQ(bytes->size(), 53u);
  EXPECT_EQ(*bytes, kGoldenCompressed);
  EXPECT_EQ(CompressedSize(GoldenTrajectory()), 53u);
}

TEST(CrazyflieCompressedTest, TheReferenceExampleDecodesToItsPointsAtTheirTimes) {
  auto decoded = DecodeCompressed(kGoldenCompressed);
  ASSERT_TRUE(decoded) << decoded.error().message;
  ASSERT_EQ(decoded->segments.size(), 4u);
  const auto pieces = CompressedToPoly4d(*decoded);
  const std::vector<std::pair<float, Eigen::Vector3f>> expected = {
      {0.0f, {0, 0, 0}},  {8.0f, {0, 0, 8}},  {16.0f, {0, 6, 8}},
      {24.0f, {3, 6, 8}}, {32.0f, {3, 0, 0}}, {40.0f, {3, 0, 0}}};
  for (const auto& [t, p] : expected) {
    EXPECT_LT((EvaluatePoly4d(pieces, t) - p).norm(), kFloatToleranceM) << "t = " << t;
  }
  // Mid-segment: the cubic Bezier (0, 0, 8, 8) at s = 1/2 is 4.
  EXPECT_NEAR(EvaluatePoly4d(pieces, 4.0f).z(), 4.0f, kFloatToleranceM);
  // Control points repeat the ends: zero velocity at every knot, as the points say.
  EXPECT_LT(EvaluatePoly4d(pieces, 8.0f, 1).norm(), kFloatToleranceM);
  // Held after the end with zero derivatives.
  EXPECT_EQ(EvaluatePoly4d(pieces, 100.0f, 1), Eigen::Vector3f::Zero());
  EXPECT_FLOAT_EQ(Poly4dDuration(pieces), 32.0f);
}

TEST(CrazyflieCompressedTest, StaleMemoryAfterTheTerminatorIsIgnored) {
  std::vector<std::uint8_t> bytes = kGoldenCompressed;
  bytes.insert(bytes.end(), {0x3f, 0x10, 0x00, 0x01, 0x02});
  auto decoded = DecodeCompressed(bytes);
  ASSERT_TRUE(decoded);
  EXPECT_EQ(decoded->segments.size(), 4u);
}

TEST(CrazyflieCompressedTest, AMissingTerminatorOrTruncatedSegmentIsCorruptData) {
  for (std::size_t cut : {0u, 7u, 8u, 12u, 50u}) {
    std::vector<std::uint8_t> bytes(kGoldenCompressed.begin(), kGoldenCompressed.begin() + cut);
    auto decoded = DecodeCompressed(bytes);
    ASSERT_FALSE(decoded) << cut;
    EXPECT_EQ(decoded.error().code, ErrorCode::kCorruptData);
  }
}

TEST(CrazyflieCompressedTest, RejectsDegreesTheFormatDoesNotHaveAndLongSegments) {
  CompressedTrajectory t;
  CompressedSegment quadratic;
  quadratic.duration_ms = 1000;
  quadratic.points[0] = {1, 2};
  t.segments.push_back(quadratic);
  EXPECT_FALSE(EncodeCompressed(t));
  t.segments[0] = CompressedSegment{70000, {}};
  EXPECT_FALSE(EncodeCompressed(t));
}

TEST(CrazyflieCompressedTest, YawIsInTenthsOfADegree) {
  CompressedTrajectory t;
  t.start = {0, 0, 0, 900};
  CompressedSegment turn;
  turn.duration_ms = 1000;
  turn.points[3] = {1800};
  t.segments.push_back(turn);
  const auto pieces = CompressedToPoly4d(t);
  ASSERT_EQ(pieces.size(), 1u);
  EXPECT_NEAR(pieces[0].coefficients[3][0], std::numbers::pi / 2, 1e-6);
  EXPECT_NEAR(pieces[0].coefficients[3][1], std::numbers::pi / 2, 1e-6);
}

TEST(CrazyfliePoly4dTest, PiecesAre132LittleEndianBytesThatRoundTrip) {
  Poly4dPiece piece;
  piece.coefficients[0] = {1.0f, 0.5f, 0, 0, 0, 0, 0, 0};
  piece.coefficients[2] = {0.25f, 0, 0, 0, 0, 0, 0, -1e-3f};
  piece.duration_s = 2.5f;
  const std::vector<Poly4dPiece> pieces = {piece, piece};
  const auto bytes = EncodePoly4d(pieces);
  ASSERT_EQ(bytes.size(), 2 * kPoly4dPieceBytes);
  // x c0 = 1.0f = 0x3f800000, little-endian.
  EXPECT_EQ(bytes[0], 0x00);
  EXPECT_EQ(bytes[3], 0x3f);
  // duration 2.5f = 0x40200000 at offset 128.
  EXPECT_EQ(bytes[128], 0x00);
  EXPECT_EQ(bytes[130], 0x20);
  EXPECT_EQ(bytes[131], 0x40);
  auto back = DecodePoly4d(bytes);
  ASSERT_TRUE(back);
  ASSERT_EQ(back->size(), 2u);
  EXPECT_EQ((*back)[1].coefficients, piece.coefficients);
  EXPECT_EQ((*back)[1].duration_s, 2.5f);
  // Firmware time: the second piece starts again at local time 0.
  EXPECT_NEAR(EvaluatePoly4d(*back, 3.0f).x(), 1.25f, kFloatToleranceM);
  EXPECT_EQ(kMaxPoly4dPieces * kPoly4dPieceBytes <= kTrajectoryMemoryBytes, true);
  EXPECT_GT((kMaxPoly4dPieces + 1) * kPoly4dPieceBytes, kTrajectoryMemoryBytes);
}

TEST(CrazyfliePoly4dTest, RejectsPartialPiecesAndNonFiniteValues) {
  EXPECT_FALSE(DecodePoly4d(std::vector<std::uint8_t>(131)));
  EXPECT_FALSE(DecodePoly4d(std::vector<std::uint8_t>{}));
  std::vector<std::uint8_t> nan(132, 0);
  nan[2] = 0xc0;
  nan[3] = 0x7f;
  EXPECT_FALSE(DecodePoly4d(nan));
}

}  // namespace
}  // namespace swan::export_
