// Crazyflie trajectory memory formats and the firmware's evaluation of them
// (reference/crazyflie-skybrush-formats.md §3).
//
// Two byte layouts, both little-endian, both for the 4096-byte trajectory memory (type 0x12):
//  - raw poly4d (§3.1): pieces of 132 bytes, `float x[8], y[8], z[8], yaw[8], duration`, power
//    coefficients in ascending order over the piece's local time tau in [0, duration] seconds,
//    metres and radians; at most 31 pieces fit.
//  - compressed (§3.2): an 8-byte start point (x, y, z int16 mm, yaw int16 0.1 degree), then
//    segments `u8 fmt, u16 duration_ms, control points` (Bezier of degree 0, 1, 3 or 7 per axis,
//    the first control point omitted because it is the previous segment's end), then a
//    terminator: a header with duration 0 (`00 00 00`).
//
// Decoders never trust their input: every fault is kCorruptData naming the byte offset. The
// evaluation functions reproduce the firmware's float32 arithmetic (pptraj.c piecewise_eval,
// pptraj_compressed.c polybezier): time is relative to the trajectory start, pieces are walked by
// subtracting their durations, and after the last piece the end point is held with zero
// derivatives. Times before 0 evaluate the first piece (the firmware extrapolates; callers keep
// the drone on the ground until the trajectory starts).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/common/error.h"

namespace swan::export_ {

inline constexpr std::size_t kTrajectoryMemoryBytes = 4096;
inline constexpr std::size_t kPoly4dPieceBytes = 132;
// 4096 / 132.
inline constexpr int kMaxPoly4dPieces = 31;
// Skybrush prefixes trajectory and light-program uploads with a 4-byte CRC (§6.5); the
// compressed trajectory we export must leave room for it so both firmwares can load it.
inline constexpr std::size_t kCrcPrefixBytes = 4;
inline constexpr std::size_t kCompressedStartBytes = 8;
inline constexpr std::size_t kCompressedTerminatorBytes = 3;
inline constexpr int kMaxSegmentDurationMs = 65535;
// A flight too long for one trajectory is flown in consecutive parts, double-buffered so that the
// part in flight is never overwritten (the firmware reads its pieces from memory while it flies
// them): part k lives in slot k % 2 of kTrajectorySlotBytes, whose first kCrcPrefixBytes are left
// for a CRC as in a single upload, so a part's bytes start at slot * 2048 + 4 and take at most
// 2044 bytes (15 poly4d pieces).
inline constexpr std::size_t kTrajectorySlots = 2;
inline constexpr std::size_t kTrajectorySlotBytes = kTrajectoryMemoryBytes / kTrajectorySlots;
inline constexpr std::size_t kMaxPartBytes = kTrajectorySlotBytes - kCrcPrefixBytes;
inline constexpr int kMaxPartPoly4dPieces = static_cast<int>(kMaxPartBytes / kPoly4dPieceBytes);

// One poly4d piece: coefficients[axis][power] for axis x, y, z, yaw (radians).
struct Poly4dPiece {
  std::array<std::array<float, 8>, 4> coefficients{};
  float duration_s = 0.0f;
};

// Exactly 132 bytes per piece (no terminator, no header).
std::vector<std::uint8_t> EncodePoly4d(std::span<const Poly4dPiece> pieces);
// kCorruptData unless the size is a positive multiple of 132 and every value is finite with a
// non-negative duration.
Expected<std::vector<Poly4dPiece>> DecodePoly4d(std::span<const std::uint8_t> bytes);

// One compressed segment: per axis (x, y, z in mm, yaw in 0.1 degree) the stored control points
// P_1..P_n of a Bezier of degree n in {0, 1, 3, 7} (P_0 is the previous segment's end point).
struct CompressedSegment {
  int duration_ms = 0;  // [1, 65535]
  std::array<std::vector<std::int16_t>, 4> points;
};

struct CompressedTrajectory {
  std::array<std::int16_t, 4> start{};  // x, y, z mm; yaw 0.1 degree
  std::vector<CompressedSegment> segments;
};

// Bytes the encoding takes: 8 + sum(3 + 2 * points) + 3 (terminator included).
std::size_t CompressedSize(const CompressedTrajectory& trajectory);
// Start point, segments, terminator. kInvalidArgument for a duration outside [1, 65535] or an
// axis with a point count other than 0, 1, 3 or 7.
Expected<std::vector<std::uint8_t>> EncodeCompressed(const CompressedTrajectory& trajectory);
// Reads up to and including the terminator; bytes after it are ignored (stale memory).
// kCorruptData for a truncated start point, segment or a missing terminator.
Expected<CompressedTrajectory> DecodeCompressed(std::span<const std::uint8_t> bytes);

// The firmware's conversion of each compressed segment into a poly4d piece (float32, metres,
// radians, local time), as in pptraj_compressed.c: a_j = C(n,j) sum_i (-1)^(j-i) C(j,i) P_i over
// s in [0,1], then c_j = a_j / T^j.
std::vector<Poly4dPiece> CompressedToPoly4d(const CompressedTrajectory& trajectory);
// The start point of a compressed trajectory in metres.
Eigen::Vector3f CompressedStartPoint(const CompressedTrajectory& trajectory);

// The firmware's piecewise_eval: the `derivative`-th derivative (0..3) of x, y, z at trajectory
// time t seconds (float32), timescale 1, no shift. Requires at least one piece.
Eigen::Vector3f EvaluatePoly4d(std::span<const Poly4dPiece> pieces, float t, int derivative = 0);
// Sum of durations in float32 (the firmware's total duration).
float Poly4dDuration(std::span<const Poly4dPiece> pieces);

// Little-endian helpers shared by the export encoders and decoders.
void AppendU16(std::vector<std::uint8_t>& out, std::uint16_t v);
void AppendU32(std::vector<std::uint8_t>& out, std::uint32_t v);
void AppendF32(std::vector<std::uint8_t>& out, float v);
std::uint16_t ReadU16(const std::uint8_t* p);
std::uint32_t ReadU32(const std::uint8_t* p);
float ReadF32(const std::uint8_t* p);

}  // namespace swan::export_
