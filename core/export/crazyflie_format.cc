#include "core/export/crazyflie_format.h"

#include <bit>
#include <cmath>
#include <string>

namespace swan::export_ {
namespace {

constexpr float kMillimetre = 0.001f;
// 0.1 degree in radians, as the firmware converts yaw (value * pi / 1800).
constexpr float kDeciDegree = 3.14159265358979f / 1800.0f;

Error Corrupt(std::size_t offset, const std::string& what) {
  return Error{ErrorCode::kCorruptData, "trajectory bytes: " + what + " at byte offset " +
                                            std::to_string(offset) +
                                            "; the file is not a valid Crazyflie trajectory"};
}

int FmtForCount(std::size_t count) {
  switch (count) {
    case 0:
      return 0;
    case 1:
      return 1;
    case 3:
      return 2;
    case 7:
      return 3;
    default:
      return -1;
  }
}

constexpr std::array<int, 4> kCountForFmt = {0, 1, 3, 7};

float Binomial(int n, int k) {
  float r = 1.0f;
  for (int i = 1; i <= k; ++i) r = r * static_cast<float>(n - k + i) / static_cast<float>(i);
  return r;
}

// Horner evaluation of the `derivative`-th derivative of an 8-coefficient polynomial, in float
// as pptraj.c polyval/polyder do.
float PolyEval(const std::array<float, 8>& c, float t, int derivative) {
  std::array<float, 8> d = c;
  int n = 8;
  for (int k = 0; k < derivative; ++k) {
    for (int i = 1; i < n; ++i)
      d[static_cast<std::size_t>(i - 1)] = static_cast<float>(i) * d[static_cast<std::size_t>(i)];
    --n;
    d[static_cast<std::size_t>(n)] = 0.0f;
  }
  if (n <= 0) return 0.0f;
  float x = d[static_cast<std::size_t>(n - 1)];
  for (int i = n - 2; i >= 0; --i) x = x * t + d[static_cast<std::size_t>(i)];
  return x;
}

}  // namespace

void AppendU16(std::vector<std::uint8_t>& out, std::uint16_t v) {
  out.push_back(static_cast<std::uint8_t>(v & 0xFF));
  out.push_back(static_cast<std::uint8_t>(v >> 8));
}

void AppendU32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>((v >> (8 * i)) & 0xFF));
}

void AppendF32(std::vector<std::uint8_t>& out, float v) {
  AppendU32(out, std::bit_cast<std::uint32_t>(v));
}

std::uint16_t ReadU16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}

std::uint32_t ReadU32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

float ReadF32(const std::uint8_t* p) { return std::bit_cast<float>(ReadU32(p)); }

std::vector<std::uint8_t> EncodePoly4d(std::span<const Poly4dPiece> pieces) {
  std::vector<std::uint8_t> out;
  out.reserve(pieces.size() * kPoly4dPieceBytes);
  for (const Poly4dPiece& piece : pieces) {
    for (const auto& axis : piece.coefficients) {
      for (float c : axis) AppendF32(out, c);
    }
    AppendF32(out, piece.duration_s);
  }
  return out;
}

Expected<std::vector<Poly4dPiece>> DecodePoly4d(std::span<const std::uint8_t> bytes) {
  if (bytes.empty() || bytes.size() % kPoly4dPieceBytes != 0) {
    return tl::unexpected(Corrupt(bytes.size(),
                                  "a poly4d trajectory must be a positive multiple "
                                  "of 132 bytes, got " +
                                      std::to_string(bytes.size()) + " bytes, ending"));
  }
  std::vector<Poly4dPiece> pieces(bytes.size() / kPoly4dPieceBytes);
  std::size_t offset = 0;
  for (Poly4dPiece& piece : pieces) {
    for (auto& axis : piece.coefficients) {
      for (float& c : axis) {
        c = ReadF32(bytes.data() + offset);
        if (!std::isfinite(c)) return tl::unexpected(Corrupt(offset, "a non-finite coefficient"));
        offset += 4;
      }
    }
    piece.duration_s = ReadF32(bytes.data() + offset);
    if (!std::isfinite(piece.duration_s) || piece.duration_s < 0.0f) {
      return tl::unexpected(Corrupt(offset, "a negative or non-finite piece duration"));
    }
    offset += 4;
  }
  return pieces;
}

std::size_t CompressedSize(const CompressedTrajectory& trajectory) {
  std::size_t size = kCompressedStartBytes + kCompressedTerminatorBytes;
  for (const CompressedSegment& segment : trajectory.segments) {
    size += 3;
    for (const auto& axis : segment.points) size += 2 * axis.size();
  }
  return size;
}

Expected<std::vector<std::uint8_t>> EncodeCompressed(const CompressedTrajectory& trajectory) {
  std::vector<std::uint8_t> out;
  out.reserve(CompressedSize(trajectory));
  for (std::int16_t v : trajectory.start) AppendU16(out, static_cast<std::uint16_t>(v));
  for (std::size_t s = 0; s < trajectory.segments.size(); ++s) {
    const CompressedSegment& segment = trajectory.segments[s];
    if (segment.duration_ms < 1 || segment.duration_ms > kMaxSegmentDurationMs) {
      return MakeError(ErrorCode::kInvalidArgument,
                       "compressed segment " + std::to_string(s) + " lasts " +
                           std::to_string(segment.duration_ms) +
                           " ms; durations must be in [1, 65535] ms (split longer segments)");
    }
    int fmt = 0;
    for (int axis = 0; axis < 4; ++axis) {
      const int code = FmtForCount(segment.points[static_cast<std::size_t>(axis)].size());
      if (code < 0) {
        return MakeError(ErrorCode::kInvalidArgument,
                         "compressed segment " + std::to_string(s) + " axis " +
                             std::to_string(axis) + " has " +
                             std::to_string(segment.points[static_cast<std::size_t>(axis)].size()) +
                             " stored control points; only Bezier degrees 0, 1, 3 and 7 exist");
      }
      fmt |= code << (2 * axis);
    }
    out.push_back(static_cast<std::uint8_t>(fmt));
    AppendU16(out, static_cast<std::uint16_t>(segment.duration_ms));
    for (const auto& axis : segment.points) {
      for (std::int16_t v : axis) AppendU16(out, static_cast<std::uint16_t>(v));
    }
  }
  out.insert(out.end(), {0, 0, 0});
  return out;
}

Expected<CompressedTrajectory> DecodeCompressed(std::span<const std::uint8_t> bytes) {
  if (bytes.size() < kCompressedStartBytes) {
    return tl::unexpected(Corrupt(bytes.size(), "the 8-byte start point is truncated"));
  }
  CompressedTrajectory trajectory;
  for (std::size_t i = 0; i < 4; ++i) {
    trajectory.start[i] = static_cast<std::int16_t>(ReadU16(bytes.data() + 2 * i));
  }
  std::size_t offset = kCompressedStartBytes;
  while (true) {
    if (offset + 3 > bytes.size()) {
      return tl::unexpected(
          Corrupt(offset, "the trajectory ends without its terminator (a 00 00 00 header)"));
    }
    const int fmt = bytes[offset];
    const int duration_ms = ReadU16(bytes.data() + offset + 1);
    if (duration_ms == 0) break;
    CompressedSegment segment;
    segment.duration_ms = duration_ms;
    std::size_t body = 0;
    for (int axis = 0; axis < 4; ++axis) {
      body += 2 * static_cast<std::size_t>(
                      kCountForFmt[static_cast<std::size_t>((fmt >> (2 * axis)) & 3)]);
    }
    if (offset + 3 + body > bytes.size()) {
      return tl::unexpected(Corrupt(offset, "a segment's control points are truncated"));
    }
    std::size_t p = offset + 3;
    for (int axis = 0; axis < 4; ++axis) {
      const int count = kCountForFmt[static_cast<std::size_t>((fmt >> (2 * axis)) & 3)];
      auto& points = segment.points[static_cast<std::size_t>(axis)];
      for (int k = 0; k < count; ++k) {
        points.push_back(static_cast<std::int16_t>(ReadU16(bytes.data() + p)));
        p += 2;
      }
    }
    trajectory.segments.push_back(std::move(segment));
    offset = p;
  }
  return trajectory;
}

Eigen::Vector3f CompressedStartPoint(const CompressedTrajectory& trajectory) {
  return {static_cast<float>(trajectory.start[0]) * kMillimetre,
          static_cast<float>(trajectory.start[1]) * kMillimetre,
          static_cast<float>(trajectory.start[2]) * kMillimetre};
}

std::vector<Poly4dPiece> CompressedToPoly4d(const CompressedTrajectory& trajectory) {
  std::vector<Poly4dPiece> pieces;
  pieces.reserve(trajectory.segments.size());
  std::array<float, 4> previous{};
  for (std::size_t axis = 0; axis < 4; ++axis) {
    previous[axis] =
        static_cast<float>(trajectory.start[axis]) * (axis == 3 ? kDeciDegree : kMillimetre);
  }
  for (const CompressedSegment& segment : trajectory.segments) {
    Poly4dPiece piece;
    const float duration = static_cast<float>(segment.duration_ms) / 1000.0f;
    piece.duration_s = duration;
    for (std::size_t axis = 0; axis < 4; ++axis) {
      const float scale = axis == 3 ? kDeciDegree : kMillimetre;
      const auto& stored = segment.points[axis];
      std::array<float, 8> control{};
      control[0] = previous[axis];
      for (std::size_t k = 0; k < stored.size(); ++k) {
        control[k + 1] = static_cast<float>(stored[k]) * scale;
      }
      const int n = static_cast<int>(stored.size());
      auto& c = piece.coefficients[axis];
      if (n == 0) {
        c[0] = control[0];
      } else if (n == 1) {
        c[0] = control[0];
        c[1] = (control[1] - control[0]) / duration;
      } else {
        // Power basis over s in [0, 1], then time-stretched to [0, T] (polybezier).
        float t_power = 1.0f;
        for (int j = 0; j <= n; ++j) {
          float sum = 0.0f;
          for (int i = 0; i <= j; ++i) {
            const float sign = ((j - i) % 2 == 0) ? 1.0f : -1.0f;
            sum += sign * Binomial(j, i) * control[static_cast<std::size_t>(i)];
          }
          c[static_cast<std::size_t>(j)] = Binomial(n, j) * sum / t_power;
          t_power *= duration;
        }
      }
      previous[axis] = control[static_cast<std::size_t>(n)];
    }
    pieces.push_back(piece);
  }
  return pieces;
}

Eigen::Vector3f EvaluatePoly4d(std::span<const Poly4dPiece> pieces, float t, int derivative) {
  for (const Poly4dPiece& piece : pieces) {
    if (t <= piece.duration_s) {
      return {PolyEval(piece.coefficients[0], t, derivative),
              PolyEval(piece.coefficients[1], t, derivative),
              PolyEval(piece.coefficients[2], t, derivative)};
    }
    t -= piece.duration_s;
  }
  if (derivative > 0 || pieces.empty()) return Eigen::Vector3f::Zero();
  const Poly4dPiece& end = pieces.back();
  return {PolyEval(end.coefficients[0], end.duration_s, 0),
          PolyEval(end.coefficients[1], end.duration_s, 0),
          PolyEval(end.coefficients[2], end.duration_s, 0)};
}

float Poly4dDuration(std::span<const Poly4dPiece> pieces) {
  float total = 0.0f;
  for (const Poly4dPiece& piece : pieces) total += piece.duration_s;
  return total;
}

}  // namespace swan::export_
