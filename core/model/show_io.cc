#include "core/model/show_io.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "core/common/npy.h"
#include "core/model/artifact_io.h"

namespace swan::internal {
namespace fs = std::filesystem;

namespace {

constexpr int kVersion = 1;
constexpr char kMetaFile[] = "show.json";
constexpr char kBreakpointsFile[] = "breakpoints.npy";
constexpr char kBreakpointOffsetsFile[] = "breakpoint_offsets.npy";
constexpr char kCoefficientsFile[] = "coefficients.npy";
constexpr char kLedTimesFile[] = "led_times.npy";
constexpr char kLedColoursFile[] = "led_colours.npy";
constexpr char kLedOffsetsFile[] = "led_offsets.npy";
constexpr char kPhasesFile[] = "phases.npy";
constexpr char kPhaseKindsFile[] = "phase_kinds.npy";
constexpr char kPhaseOffsetsFile[] = "phase_offsets.npy";
constexpr char kPadsFile[] = "pads.npy";
// Bounds that only a corrupt file exceeds.
constexpr int kMaxDrones = 1 << 24;
constexpr std::int64_t kMaxEntries = std::int64_t{1} << 40;
// Loading: metadata, then ten arrays, then validation.
constexpr double kLoadSteps = 12.0;

std::string DroneName(std::size_t d) { return "drone " + std::to_string(d); }

// CSR offsets of D drones: D + 1 values from 0 to `total`, each drone holding at least
// `min_per_drone` entries.
Expected<void> CheckOffsets(const fs::path& file, const std::vector<std::int64_t>& offsets,
                            std::int64_t total, std::int64_t min_per_drone) {
  if (offsets.front() != 0) return tl::unexpected(CorruptFile(file, "the first offset is not 0"));
  for (std::size_t d = 0; d + 1 < offsets.size(); ++d) {
    if (offsets[d + 1] - offsets[d] < min_per_drone) {
      return tl::unexpected(
          CorruptFile(file, DroneName(d) + " has " + std::to_string(offsets[d + 1] - offsets[d]) +
                                " entries, fewer than " + std::to_string(min_per_drone)));
    }
  }
  if (offsets.back() != total) {
    return tl::unexpected(CorruptFile(file, "the last offset is " + std::to_string(offsets.back()) +
                                                " but the data has " + std::to_string(total) +
                                                " entries"));
  }
  return {};
}

Expected<void> CheckFinite(const fs::path& file, const std::vector<double>& values,
                           std::int64_t row_size) {
  const auto bad =
      std::find_if(values.begin(), values.end(), [](double v) { return !std::isfinite(v); });
  if (bad == values.end()) return {};
  return tl::unexpected(CorruptFile(
      file, "row " + std::to_string((bad - values.begin()) / row_size) + " is not finite"));
}

// Appends every drone's values in drone order; `offsets` receives the CSR offsets in rows of
// `row_size` values.
template <typename T>
std::vector<T> Concatenate(const Show& show, std::size_t row_size,
                           std::vector<std::int64_t>* offsets,
                           const std::function<void(const DroneTrack&, std::vector<T>*)>& append) {
  std::vector<T> values;
  offsets->assign(1, 0);
  for (const DroneTrack& drone : show.drones) {
    append(drone, &values);
    offsets->push_back(static_cast<std::int64_t>(values.size() / row_size));
  }
  return values;
}

}  // namespace

Expected<void> SaveShowArtifact(const Show& show, const fs::path& dir, std::string_view format,
                                const nlohmann::json& extra, const Progress& progress) {
  if (auto ok = show.Validate(); !ok) {
    return tl::unexpected(ok.error().WithContext("cannot save the show to '" + dir.string() + "'"));
  }
  const auto drone_count = static_cast<std::int64_t>(show.DroneCount());
  const int degree = std::max(0, show.Degree());

  std::vector<std::int64_t> breakpoint_offsets;
  NpyArray<double> breakpoints;
  breakpoints.data = Concatenate<double>(show, 1, &breakpoint_offsets,
                                         [](const DroneTrack& drone, std::vector<double>* out) {
                                           const auto b = drone.path.Breakpoints();
                                           out->insert(out->end(), b.begin(), b.end());
                                         });
  breakpoints.shape = {static_cast<std::int64_t>(breakpoints.data.size())};
  const std::int64_t piece_count = breakpoints.shape[0] - drone_count;

  std::vector<std::int64_t> unused_offsets;
  NpyArray<double> coefficients;
  coefficients.data = Concatenate<double>(show, 1, &unused_offsets,
                                          [](const DroneTrack& drone, std::vector<double>* out) {
                                            const auto c = drone.path.Coefficients();
                                            out->insert(out->end(), c.begin(), c.end());
                                          });
  coefficients.shape = {piece_count, 3, degree + 1};

  std::vector<std::int64_t> led_offsets;
  NpyArray<double> led_times;
  led_times.data = Concatenate<double>(show, 1, &led_offsets,
                                       [](const DroneTrack& drone, std::vector<double>* out) {
                                         for (const auto& k : drone.leds.keyframes) {
                                           out->push_back(k.time_s);
                                         }
                                       });
  const auto led_count = static_cast<std::int64_t>(led_times.data.size());
  led_times.shape = {led_count};
  NpyArray<std::uint8_t> led_colours;
  led_colours.data = Concatenate<std::uint8_t>(
      show, 3, &unused_offsets, [](const DroneTrack& drone, std::vector<std::uint8_t>* out) {
        for (const auto& k : drone.leds.keyframes)
          out->insert(out->end(), k.rgb.begin(), k.rgb.end());
      });
  led_colours.shape = {led_count, 3};

  std::vector<std::int64_t> phase_offsets;
  NpyArray<double> phases;
  phases.data = Concatenate<double>(show, 2, &phase_offsets,
                                    [](const DroneTrack& drone, std::vector<double>* out) {
                                      for (const PhaseSpan& s : drone.phases) {
                                        out->push_back(s.begin_s);
                                        out->push_back(s.end_s);
                                      }
                                    });
  const auto phase_count = static_cast<std::int64_t>(phases.data.size() / 2);
  phases.shape = {phase_count, 2};
  NpyArray<std::uint8_t> phase_kinds;
  phase_kinds.data = Concatenate<std::uint8_t>(
      show, 1, &unused_offsets, [](const DroneTrack& drone, std::vector<std::uint8_t>* out) {
        for (const PhaseSpan& s : drone.phases) out->push_back(static_cast<std::uint8_t>(s.phase));
      });
  phase_kinds.shape = {phase_count};

  NpyArray<double> pads;
  pads.data = Concatenate<double>(
      show, 3, &unused_offsets, [](const DroneTrack& drone, std::vector<double>* out) {
        out->insert(out->end(), drone.pad_m.data(), drone.pad_m.data() + 3);
      });
  pads.shape = {drone_count, 3};

  const std::vector<std::int64_t> offsets_shape = {drone_count + 1};
  nlohmann::json meta = {{"format", format},
                         {"version", kVersion},
                         {"drone_count", drone_count},
                         {"duration_s", show.duration_s},
                         {"vehicle_preset", show.vehicle_preset},
                         {"plane", ShowPlaneName(show.plane)},
                         {"degree", degree},
                         {"piece_count", piece_count},
                         {"led_keyframe_count", led_count},
                         {"phase_count", phase_count}};
  meta.update(extra);
  return RunSteps({
                      [&] { return WriteNpy(dir / kBreakpointsFile, breakpoints); },
                      [&] {
                        return WriteNpy(dir / kBreakpointOffsetsFile,
                                        NpyArray<std::int64_t>{offsets_shape, breakpoint_offsets});
                      },
                      [&] { return WriteNpy(dir / kCoefficientsFile, coefficients); },
                      [&] { return WriteNpy(dir / kLedTimesFile, led_times); },
                      [&] { return WriteNpy(dir / kLedColoursFile, led_colours); },
                      [&] {
                        return WriteNpy(dir / kLedOffsetsFile,
                                        NpyArray<std::int64_t>{offsets_shape, led_offsets});
                      },
                      [&] { return WriteNpy(dir / kPhasesFile, phases); },
                      [&] { return WriteNpy(dir / kPhaseKindsFile, phase_kinds); },
                      [&] {
                        return WriteNpy(dir / kPhaseOffsetsFile,
                                        NpyArray<std::int64_t>{offsets_shape, phase_offsets});
                      },
                      [&] { return WriteNpy(dir / kPadsFile, pads); },
                      [&] { return WriteJsonFile(dir / kMetaFile, meta); },
                  },
                  progress, "writing show");
}

Expected<LoadedShow> LoadShowArtifact(const fs::path& dir, std::string_view format,
                                      const Progress& progress) {
  if (auto ok = RequireDirectory(dir); !ok) return tl::unexpected(ok.error());
  LoadedShow loaded;
  loaded.meta_file = dir / kMetaFile;
  auto meta = ReadJsonFile(loaded.meta_file);
  if (!meta) return tl::unexpected(meta.error());
  loaded.meta = std::move(*meta);

  JsonReader reader(loaded.meta, loaded.meta_file);
  reader.ExpectFormat(format, kVersion);
  const int drone_count = reader.Int("drone_count", 0, kMaxDrones);
  Show& show = loaded.show;
  show.duration_s = reader.Double("duration_s", 0.0);
  show.vehicle_preset = reader.String("vehicle_preset");
  show.plane = reader.Choice("plane", {"vertical", "horizontal"}) == 1 ? ShowPlane::kHorizontal
                                                                       : ShowPlane::kVertical;
  const int degree = reader.Int("degree", 0, PiecewisePolynomial::kMaxDegree);
  const std::int64_t piece_count = reader.Int64("piece_count", 0, kMaxEntries);
  const std::int64_t led_count = reader.Int64("led_keyframe_count", 0, kMaxEntries);
  const std::int64_t phase_count = reader.Int64("phase_count", 0, kMaxEntries);
  if (auto ok = reader.Status(); !ok) return tl::unexpected(ok.error());

  int step = 0;
  auto advance = [&]() -> Expected<void> {
    progress.Report(++step / kLoadSteps, "reading show");
    return CheckCancelled(progress);
  };
  const std::int64_t d = drone_count;
  const std::int64_t offsets_size = d + 1;

  if (auto ok = advance(); !ok) return tl::unexpected(ok.error());
  auto breakpoint_offsets =
      ReadNpyShaped<std::int64_t>(dir / kBreakpointOffsetsFile, {offsets_size});
  if (!breakpoint_offsets) return tl::unexpected(breakpoint_offsets.error());
  // Each drone has one breakpoint more than pieces, and at least one piece.
  if (auto ok =
          CheckOffsets(dir / kBreakpointOffsetsFile, breakpoint_offsets->data, piece_count + d, 2);
      !ok) {
    return tl::unexpected(ok.error());
  }
  if (auto ok = advance(); !ok) return tl::unexpected(ok.error());
  auto breakpoints = ReadNpyShaped<double>(dir / kBreakpointsFile, {piece_count + d});
  if (!breakpoints) return tl::unexpected(breakpoints.error());
  if (auto ok = CheckFinite(dir / kBreakpointsFile, breakpoints->data, 1); !ok) {
    return tl::unexpected(ok.error());
  }
  for (std::size_t k = 0; k + 1 < static_cast<std::size_t>(offsets_size); ++k) {
    const auto begin = static_cast<std::size_t>(breakpoint_offsets->data[k]);
    const auto end = static_cast<std::size_t>(breakpoint_offsets->data[k + 1]);
    for (std::size_t i = begin + 1; i < end; ++i) {
      if (!(breakpoints->data[i] > breakpoints->data[i - 1])) {
        return tl::unexpected(
            CorruptFile(dir / kBreakpointsFile, DroneName(k) +
                                                    "'s breakpoints are not strictly increasing at "
                                                    "index " +
                                                    std::to_string(i - begin)));
      }
    }
  }
  if (auto ok = advance(); !ok) return tl::unexpected(ok.error());
  auto coefficients = ReadNpyShaped<double>(dir / kCoefficientsFile, {piece_count, 3, degree + 1});
  if (!coefficients) return tl::unexpected(coefficients.error());
  const std::int64_t coefficients_per_piece = std::int64_t{3} * (degree + 1);
  if (auto ok = CheckFinite(dir / kCoefficientsFile, coefficients->data, coefficients_per_piece);
      !ok) {
    return tl::unexpected(ok.error());
  }

  if (auto ok = advance(); !ok) return tl::unexpected(ok.error());
  auto led_offsets = ReadNpyShaped<std::int64_t>(dir / kLedOffsetsFile, {offsets_size});
  if (!led_offsets) return tl::unexpected(led_offsets.error());
  if (auto ok = CheckOffsets(dir / kLedOffsetsFile, led_offsets->data, led_count, 0); !ok) {
    return tl::unexpected(ok.error());
  }
  if (auto ok = advance(); !ok) return tl::unexpected(ok.error());
  auto led_times = ReadNpyShaped<double>(dir / kLedTimesFile, {led_count});
  if (!led_times) return tl::unexpected(led_times.error());
  if (auto ok = CheckFinite(dir / kLedTimesFile, led_times->data, 1); !ok) {
    return tl::unexpected(ok.error());
  }
  if (auto ok = advance(); !ok) return tl::unexpected(ok.error());
  auto led_colours = ReadNpyShaped<std::uint8_t>(dir / kLedColoursFile, {led_count, 3});
  if (!led_colours) return tl::unexpected(led_colours.error());

  if (auto ok = advance(); !ok) return tl::unexpected(ok.error());
  auto phase_offsets = ReadNpyShaped<std::int64_t>(dir / kPhaseOffsetsFile, {offsets_size});
  if (!phase_offsets) return tl::unexpected(phase_offsets.error());
  if (auto ok = CheckOffsets(dir / kPhaseOffsetsFile, phase_offsets->data, phase_count, 0); !ok) {
    return tl::unexpected(ok.error());
  }
  if (auto ok = advance(); !ok) return tl::unexpected(ok.error());
  auto phases = ReadNpyShaped<double>(dir / kPhasesFile, {phase_count, 2});
  if (!phases) return tl::unexpected(phases.error());
  if (auto ok = CheckFinite(dir / kPhasesFile, phases->data, 2); !ok) {
    return tl::unexpected(ok.error());
  }
  if (auto ok = advance(); !ok) return tl::unexpected(ok.error());
  auto phase_kinds = ReadNpyShaped<std::uint8_t>(dir / kPhaseKindsFile, {phase_count});
  if (!phase_kinds) return tl::unexpected(phase_kinds.error());
  for (std::size_t q = 0; q < phase_kinds->data.size(); ++q) {
    if (phase_kinds->data[q] >= kFlightPhaseCount) {
      return tl::unexpected(
          CorruptFile(dir / kPhaseKindsFile, "entry " + std::to_string(q) + " is " +
                                                 std::to_string(phase_kinds->data[q]) +
                                                 ", not a flight phase"));
    }
  }

  if (auto ok = advance(); !ok) return tl::unexpected(ok.error());
  auto pads = ReadNpyShaped<double>(dir / kPadsFile, {d, 3});
  if (!pads) return tl::unexpected(pads.error());
  if (auto ok = CheckFinite(dir / kPadsFile, pads->data, 3); !ok) {
    return tl::unexpected(ok.error());
  }

  const auto piece_size = static_cast<std::size_t>(coefficients_per_piece);
  show.drones.resize(static_cast<std::size_t>(drone_count));
  for (std::size_t k = 0; k < show.drones.size(); ++k) {
    DroneTrack& drone = show.drones[k];
    const auto b_begin = static_cast<std::size_t>(breakpoint_offsets->data[k]);
    const auto b_end = static_cast<std::size_t>(breakpoint_offsets->data[k + 1]);
    // Drone k's pieces follow those of the drones before it: b_begin - k of them.
    const std::size_t piece_begin = b_begin - k;
    const std::size_t pieces = b_end - b_begin - 1;
    const auto c_begin =
        coefficients->data.begin() + static_cast<std::ptrdiff_t>(piece_begin * piece_size);
    drone.path = PiecewisePolynomial(
        degree,
        std::vector<double>(breakpoints->data.begin() + static_cast<std::ptrdiff_t>(b_begin),
                            breakpoints->data.begin() + static_cast<std::ptrdiff_t>(b_end)),
        std::vector<double>(c_begin, c_begin + static_cast<std::ptrdiff_t>(pieces * piece_size)));
    for (auto i = static_cast<std::size_t>(led_offsets->data[k]);
         i < static_cast<std::size_t>(led_offsets->data[k + 1]); ++i) {
      drone.leds.keyframes.push_back(
          {led_times->data[i],
           {led_colours->data[3 * i], led_colours->data[3 * i + 1], led_colours->data[3 * i + 2]}});
    }
    for (auto q = static_cast<std::size_t>(phase_offsets->data[k]);
         q < static_cast<std::size_t>(phase_offsets->data[k + 1]); ++q) {
      drone.phases.push_back({phases->data[2 * q], phases->data[2 * q + 1],
                              static_cast<FlightPhase>(phase_kinds->data[q])});
    }
    drone.pad_m = Eigen::Vector3d(pads->data[3 * k], pads->data[3 * k + 1], pads->data[3 * k + 2]);
    if (auto ok = drone.leds.Validate(); !ok) {
      return tl::unexpected(AsCorrupt(dir / kLedTimesFile, ok.error().WithContext(DroneName(k))));
    }
    if (auto ok = ValidatePhaseSpans(drone.phases); !ok) {
      return tl::unexpected(AsCorrupt(dir / kPhasesFile, ok.error().WithContext(DroneName(k))));
    }
  }
  if (auto ok = show.Validate(); !ok)
    return tl::unexpected(AsCorrupt(loaded.meta_file, ok.error()));
  progress.Report(1.0, "show loaded");
  return loaded;
}

}  // namespace swan::internal
