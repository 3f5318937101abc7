// Every export decoder over a few thousand seeded random and mutated inputs (the libFuzzer
// targets' bodies, tests/fuzz/export_fuzz_targets.h), so g++ CI exercises them too. A crash, a
// sanitizer report or a trap in a target fails the test.
#include <gtest/gtest.h>

#include <functional>

#include "core/common/rng.h"
#include "tests/core/export/export_test_show.h"
#include "tests/fuzz/export_fuzz_targets.h"

namespace swan::export_ {
namespace {

constexpr int kInputsPerDecoder = 3000;
constexpr std::size_t kMaxRandomBytes = 300;

using Target = std::function<void(std::span<const std::uint8_t>)>;

std::vector<std::uint8_t> ToBytes(const std::string& s) { return {s.begin(), s.end()}; }

// Random bytes, or a valid seed with bit flips, byte changes, truncation, duplication or
// insertion.
std::vector<std::uint8_t> Mutate(Rng& rng, const std::vector<std::vector<std::uint8_t>>& seeds) {
  std::vector<std::uint8_t> data;
  if (seeds.empty() || rng.UniformInt(4) == 0) {
    data.resize(rng.UniformInt(kMaxRandomBytes));
    for (auto& b : data) b = static_cast<std::uint8_t>(rng.NextU64());
    return data;
  }
  data = seeds[rng.UniformInt(seeds.size())];
  const int edits = 1 + static_cast<int>(rng.UniformInt(4));
  for (int e = 0; e < edits; ++e) {
    switch (rng.UniformInt(5)) {
      case 0:
        if (!data.empty())
          data[rng.UniformInt(data.size())] ^= static_cast<std::uint8_t>(1u << rng.UniformInt(8));
        break;
      case 1:
        if (!data.empty())
          data[rng.UniformInt(data.size())] = static_cast<std::uint8_t>(rng.NextU64());
        break;
      case 2:
        data.resize(rng.UniformInt(data.size() + 1));
        break;
      case 3: {
        const std::size_t at = rng.UniformInt(data.size() + 1);
        data.insert(data.begin() + static_cast<std::ptrdiff_t>(at),
                    static_cast<std::uint8_t>(rng.NextU64()));
        break;
      }
      default:
        if (!data.empty() && data.size() < 4096) {
          const std::size_t at = rng.UniformInt(data.size());
          const std::size_t len = 1 + rng.UniformInt(std::min<std::size_t>(16, data.size() - at));
          std::vector<std::uint8_t> chunk(data.begin() + static_cast<std::ptrdiff_t>(at),
                                          data.begin() + static_cast<std::ptrdiff_t>(at + len));
          data.insert(data.begin() + static_cast<std::ptrdiff_t>(at), chunk.begin(), chunk.end());
        }
        break;
    }
  }
  return data;
}

void RunTarget(const Target& target, const std::vector<std::vector<std::uint8_t>>& seeds,
               std::uint64_t seed) {
  Rng rng(seed);
  for (const auto& s : seeds) target(s);
  for (int i = 0; i < kInputsPerDecoder; ++i) {
    const auto data = Mutate(rng, seeds);
    target(data);
  }
}

// Seeds: the files of a real export of a tiny show.
struct Seeds {
  std::vector<std::vector<std::uint8_t>> poly4d, compressed, lights, stock, skyc, swarm, csv, b64;
};

const Seeds& ExportSeeds() {
  static const Seeds seeds = [] {
    Seeds s;
    const SafeShow safe = testing::MakeTestSafeShow({.drones = 2, .duration_s = 12.0});
    Verifier pass;
    pass.show = [](const Show&, const Progress&) -> Expected<SafetyCertificate> {
      SafetyCertificate c;
      c.passed = true;
      return c;
    };
    auto result = ExportShow(safe, kAllExportFormats, ExportParams{}, pass);
    if (!result) return s;
    for (const ExportFile& f : result->files) {
      const auto bytes = ToBytes(f.bytes);
      if (f.path.ends_with("trajectory.bin")) s.poly4d.push_back(bytes);
      if (f.path.ends_with("lights.bin")) {
        s.lights.push_back(bytes);
        s.b64.push_back(ToBytes(Base64Encode(bytes)));
      }
      if (f.path.ends_with("leds.csv")) s.stock.push_back(bytes);
      if (f.path.ends_with(".skyc")) {
        s.skyc.push_back(bytes);
        // A stored (uncompressed) copy, so that mutations reach the JSON.
        if (auto entries = ReadZip(bytes)) {
          if (auto stored = WriteZip(*entries, false)) s.skyc.push_back(ToBytes(*stored));
        }
      }
      if (f.path.starts_with("crazyswarm2/drone")) s.swarm.push_back(bytes);
      if (f.path.starts_with("csv/drone")) s.csv.push_back(bytes);
    }
    // A compressed seed: the reference example (§3.2) and a longer trajectory.
    s.compressed.push_back({0,    0,    0,    0,    0,    0,    0,    0,  0x20, 0x40, 0x1f, 0,  0,
                            0x40, 0x1f, 0x40, 0x1f, 0xff, 0x10, 0x00, 1,  2,    3,    4,    5,  6,
                            7,    8,    9,    10,   11,   12,   13,   14, 15,   16,   17,   18, 19,
                            20,   21,   22,   23,   24,   25,   26,   27, 28,   0,    0,    0});
    return s;
  }();
  return seeds;
}

TEST(ExportDecoderFuzzTest, Poly4dDecoderSurvivesRandomAndMutatedInputs) {
  ASSERT_FALSE(ExportSeeds().poly4d.empty());
  RunTarget(fuzz::FuzzPoly4d, ExportSeeds().poly4d, 1);
}

TEST(ExportDecoderFuzzTest, CompressedDecoderSurvivesRandomAndMutatedInputs) {
  RunTarget(fuzz::FuzzCompressed, ExportSeeds().compressed, 2);
}

TEST(ExportDecoderFuzzTest, LightProgramDecoderSurvivesRandomAndMutatedInputs) {
  ASSERT_FALSE(ExportSeeds().lights.empty());
  RunTarget(fuzz::FuzzLightProgram, ExportSeeds().lights, 3);
}

TEST(ExportDecoderFuzzTest, StockLedScheduleDecoderSurvivesRandomAndMutatedInputs) {
  RunTarget(fuzz::FuzzStockLedSchedule, ExportSeeds().stock, 4);
}

TEST(ExportDecoderFuzzTest, Base64DecoderSurvivesRandomAndMutatedInputs) {
  RunTarget(fuzz::FuzzBase64, ExportSeeds().b64, 5);
}

TEST(ExportDecoderFuzzTest, ZipAndSkycDecodersSurviveRandomAndMutatedInputs) {
  ASSERT_FALSE(ExportSeeds().skyc.empty());
  RunTarget(fuzz::FuzzZip, ExportSeeds().skyc, 6);
  RunTarget(fuzz::FuzzSkyc, ExportSeeds().skyc, 7);
}

TEST(ExportDecoderFuzzTest, CsvDecodersSurviveRandomAndMutatedInputs) {
  RunTarget(fuzz::FuzzCrazyswarm2Csv, ExportSeeds().swarm, 8);
  RunTarget(fuzz::FuzzSampleCsv, ExportSeeds().csv, 9);
}

}  // namespace
}  // namespace swan::export_
