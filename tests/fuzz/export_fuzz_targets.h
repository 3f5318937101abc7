// The bodies of the export decoders' fuzz targets, shared by the libFuzzer entry points in this
// folder (built with clang -fsanitize=fuzzer, SWAN_BUILD_FUZZERS=ON) and by the seeded gtest in
// tests/core/export/decoder_fuzz_test.cc that runs them under g++ in CI. Each must accept any
// bytes: a decoder returns a value or an error, and whatever it returns can be evaluated.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "core/export/crazyflie_format.h"
#include "core/export/export.h"
#include "core/export/light_program.h"
#include "core/export/zip.h"

namespace swan::export_::fuzz {

inline std::string_view Text(std::span<const std::uint8_t> data) {
  return {reinterpret_cast<const char*>(data.data()), data.size()};
}

inline void Touch(const PiecewisePolynomial& path) {
  if (path.Empty()) return;
  volatile double sink = 0.0;
  for (double t : {path.StartTime(), 0.5 * (path.StartTime() + path.EndTime()), path.EndTime()}) {
    sink = sink + path.Evaluate(t).sum() + path.Evaluate(t, 2).sum();
  }
}

inline void Touch(const LedTrack& leds) {
  volatile int sink = 0;
  for (double t : {0.0, 1.0, 100.0}) sink = sink + leds.ColourAt(t)[0];
}

// The same bytes flown as two consecutive trajectory parts, the second starting inside, at the
// end of or after the first (a start time that depends on the input).
inline void TouchAsParts(std::span<const std::uint8_t> data, bool compressed) {
  const double second = 1.0 + 0.25 * static_cast<double>(data.size() % 9);
  const std::array<CrazyfliePartBytes, 2> parts = {CrazyfliePartBytes{data, compressed, 1.0},
                                                   CrazyfliePartBytes{data, compressed, second}};
  if (auto path = DecodeCrazyflieParts(parts, 10.0)) Touch(*path);
}

inline void FuzzPoly4d(std::span<const std::uint8_t> data) {
  if (auto pieces = DecodePoly4d(data)) {
    volatile float sink = EvaluatePoly4d(*pieces, 0.5f, 1).sum() + Poly4dDuration(*pieces);
    (void)sink;
    if (auto path = DecodeCrazyflieTrajectory(data, false, 1.0, 10.0)) Touch(*path);
    TouchAsParts(data, false);
  }
}

inline void FuzzCompressed(std::span<const std::uint8_t> data) {
  if (auto trajectory = DecodeCompressed(data)) {
    const auto pieces = CompressedToPoly4d(*trajectory);
    if (!pieces.empty()) {
      volatile float sink = EvaluatePoly4d(pieces, 1.0f, 2).sum();
      (void)sink;
    }
    // Re-encoding what was decoded gives the same bytes up to the terminator.
    auto again = EncodeCompressed(*trajectory);
    if (!again || again->size() > data.size()) __builtin_trap();
    for (std::size_t i = 0; i + 3 < again->size(); ++i) {
      if ((*again)[i] != data[i]) __builtin_trap();
    }
    if (auto path = DecodeCrazyflieTrajectory(data, true, 1.0, 10.0)) Touch(*path);
    TouchAsParts(data, true);
  }
}

inline void FuzzLightProgram(std::span<const std::uint8_t> data) {
  if (auto leds = DecodeLightProgram(data)) Touch(*leds);
}

inline void FuzzStockLedSchedule(std::span<const std::uint8_t> data) {
  if (auto leds = DecodeStockLedSchedule(Text(data))) Touch(*leds);
}

inline void FuzzBase64(std::span<const std::uint8_t> data) {
  if (auto bytes = Base64Decode(Text(data))) {
    if (Base64Encode(*bytes) != Text(data)) __builtin_trap();
  }
}

inline void FuzzZip(std::span<const std::uint8_t> data) {
  if (auto entries = ReadZip(data, std::size_t{1} << 24)) {
    volatile std::size_t sink = entries->size();
    (void)sink;
  }
}

inline void FuzzSkyc(std::span<const std::uint8_t> data) {
  if (auto drones = DecodeSkyc(data, 10.0)) {
    for (const SkycDrone& d : *drones) {
      Touch(d.path);
      Touch(d.leds);
    }
  }
}

inline void FuzzCrazyswarm2Csv(std::span<const std::uint8_t> data) {
  if (auto path = DecodeCrazyswarm2Csv(Text(data), 0.0, 10.0)) Touch(*path);
}

inline void FuzzSampleCsv(std::span<const std::uint8_t> data) {
  if (auto track = DecodeSampleCsv(Text(data))) {
    Touch(track->path);
    Touch(track->leds);
  }
}

}  // namespace swan::export_::fuzz
