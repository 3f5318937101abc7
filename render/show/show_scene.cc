#include "render/show/show_scene.h"

#include <tbb/parallel_for.h>

#include <array>
#include <cmath>
#include <string>
#include <utility>

namespace swan::render {
namespace {

constexpr std::array<std::pair<DroneStyle, std::string_view>, 3> kStyleNames = {{
    {DroneStyle::kLit, "lit"},
    {DroneStyle::kLitAndDark, "lit-and-dark"},
    {DroneStyle::kAllocation, "allocation"},
}};

// Allocation colours (the paper's Figure 2, bottom row): green for newly allocated drones, white
// for reassigned ones; idle drones dim so that the formation still reads.
constexpr std::array<float, 3> kNewlyAllocatedGreen = {0.15F, 1.0F, 0.35F};
constexpr std::array<float, 3> kReassignedWhite = {0.95F, 0.95F, 0.95F};
constexpr std::array<float, 3> kIdleGrey = {0.33F, 0.33F, 0.36F};
// A drone with its LEDs off, as a dark body against the night sky (kLitAndDark).
constexpr std::array<float, 3> kDarkBody = {0.2F, 0.2F, 0.22F};
// Interior samples per path piece for ShowBounds, on top of the piece's ends.
constexpr int kBoundsSamplesPerPiece = 4;
// The newest trail sample's opacity.
constexpr float kTrailHeadAlpha = 0.7F;

Eigen::Vector3f LedColour(const Rgb& rgb) {
  return Eigen::Vector3f(rgb[0], rgb[1], rgb[2]) / 255.0F;
}

Eigen::Vector3f Colour(const std::array<float, 3>& rgb) { return {rgb[0], rgb[1], rgb[2]}; }

bool IsOff(const Rgb& rgb) { return rgb[0] == 0 && rgb[1] == 0 && rgb[2] == 0; }

Expected<void> CheckRange(const char* field, double value, double min, double max, bool open_min) {
  const bool ok = std::isfinite(value) && (open_min ? value > min : value >= min) && value <= max;
  if (ok) return {};
  return MakeError(ErrorCode::kInvalidParams, std::string("render option ") + field + " = " +
                                                  std::to_string(value) + " is outside " +
                                                  (open_min ? "(" : "[") + std::to_string(min) +
                                                  ", " + std::to_string(max) + "]");
}

}  // namespace

std::string_view DroneStyleName(DroneStyle style) {
  for (const auto& [value, name] : kStyleNames) {
    if (value == style) return name;
  }
  return "unknown";
}

Expected<DroneStyle> ParseDroneStyle(std::string_view name) {
  for (const auto& [value, style_name] : kStyleNames) {
    if (style_name == name) return value;
  }
  return MakeError(ErrorCode::kInvalidArgument,
                   "unknown drone style \"" + std::string(name) +
                       "\"; valid styles are: lit, lit-and-dark, allocation");
}

Expected<void> ShowRenderOptions::Validate() const {
  if (auto ok = CheckRange("drone_radius_m", drone_radius_m, 0.0, 10.0, true); !ok) return ok;
  if (auto ok = CheckRange("min_drone_radius_px", min_drone_radius_px, 0.5, 64.0, false); !ok) {
    return ok;
  }
  if (auto ok = CheckRange("glow_radius_factor", glow_radius_factor, 1.0, 16.0, false); !ok) {
    return ok;
  }
  if (auto ok = CheckRange("glow_strength", glow_strength, 0.0, 4.0, false); !ok) return ok;
  if (auto ok = CheckRange("trail_s", trail_s, 0.0, 60.0, false); !ok) return ok;
  if (auto ok = CheckRange("trail_samples", trail_samples, 2, 256, false); !ok) return ok;
  if (volume && !volume->IsValid()) {
    return MakeError(ErrorCode::kInvalidParams,
                     "render option volume is not a valid box (min must not exceed max)");
  }
  return {};
}

Bounds ShowBounds(const Show& show) {
  if (show.drones.empty()) return Bounds::Around(Eigen::Vector3d::Zero());
  std::vector<Bounds> per_drone(show.drones.size());
  tbb::parallel_for(std::size_t{0}, show.drones.size(), [&](std::size_t k) {
    const DroneTrack& drone = show.drones[k];
    Bounds box = Bounds::Around(drone.pad_m);
    const PiecewisePolynomial& path = drone.path;
    const auto breakpoints = path.Breakpoints();
    for (int piece = 0; piece < path.PieceCount(); ++piece) {
      const double begin = breakpoints[piece];
      const double end = breakpoints[piece + 1];
      for (int i = 0; i <= kBoundsSamplesPerPiece + 1; ++i) {
        const double t = begin + (end - begin) * i / (kBoundsSamplesPerPiece + 1);
        box.Extend(path.Evaluate(t));
      }
    }
    per_drone[k] = box;
  });
  Bounds all = per_drone.front();
  for (const Bounds& box : per_drone) {
    all.Extend(box.min);
    all.Extend(box.max);
  }
  all.min.z() = std::min(all.min.z(), 0.0);
  return all;
}

std::optional<DroneLook> DroneLookAt(const DroneTrack& drone, double t, DroneStyle style) {
  const Rgb led = drone.leds.ColourAt(t);
  const bool off = IsOff(led);
  switch (style) {
    case DroneStyle::kLit:
      if (off) return std::nullopt;
      return DroneLook{LedColour(led), true};
    case DroneStyle::kLitAndDark:
      if (off) return DroneLook{Colour(kDarkBody), false};
      return DroneLook{LedColour(led), true};
    case DroneStyle::kAllocation:
      switch (drone.PhaseAt(t)) {
        case FlightPhase::kTakeoff:
          return DroneLook{Colour(kNewlyAllocatedGreen), true};
        case FlightPhase::kTransition:
          return DroneLook{Colour(kReassignedWhite), true};
        case FlightPhase::kActive:
          return DroneLook{off ? Colour(kIdleGrey) : LedColour(led), true};
        case FlightPhase::kGround:
        case FlightPhase::kLanding:
          return DroneLook{Colour(kIdleGrey), true};
      }
  }
  return std::nullopt;
}

std::vector<DroneInstance> DroneInstancesAt(const Show& show, double t,
                                            const ShowRenderOptions& options) {
  const std::size_t n = show.drones.size();
  std::vector<std::optional<DroneInstance>> slots(n);
  tbb::parallel_for(std::size_t{0}, n, [&](std::size_t k) {
    const DroneTrack& drone = show.drones[k];
    const auto look = DroneLookAt(drone, t, options.drone_style);
    if (!look) return;
    DroneInstance instance;
    instance.drone = static_cast<int>(k);
    instance.position = drone.path.Evaluate(t).cast<float>();
    instance.colour = look->colour;
    instance.glows = look->glows;
    slots[k] = instance;
  });
  std::vector<DroneInstance> out;
  out.reserve(n);
  for (bool glowing : {false, true}) {
    for (const auto& slot : slots) {
      if (slot && slot->glows == glowing) out.push_back(*slot);
    }
  }
  return out;
}

std::vector<TrailPoint> TrailSegmentsAt(const Show& show, double t,
                                        const ShowRenderOptions& options) {
  if (options.trail_s <= 0.0 || show.drones.empty()) return {};
  const int samples = options.trail_samples;
  const std::size_t n = show.drones.size();
  const double start = std::max(t - options.trail_s, 0.0);
  std::vector<std::vector<TrailPoint>> per_drone(n);
  tbb::parallel_for(std::size_t{0}, n, [&](std::size_t k) {
    const DroneTrack& drone = show.drones[k];
    std::vector<TrailPoint>& segments = per_drone[k];
    TrailPoint previous;
    bool previous_drawn = false;
    for (int i = 0; i < samples; ++i) {
      const double fraction = static_cast<double>(i) / (samples - 1);
      const double ti = start + (t - start) * fraction;
      const auto look = DroneLookAt(drone, ti, options.drone_style);
      const bool drawn = look && look->glows;
      TrailPoint point;
      if (drawn) {
        point.position = drone.path.Evaluate(ti).cast<float>();
        point.rgba << look->colour, kTrailHeadAlpha * static_cast<float>(fraction);
      }
      if (drawn && previous_drawn) {
        TrailPoint older = previous;
        older.rgba.head<3>() = point.rgba.head<3>();
        segments.push_back(older);
        segments.push_back(point);
      }
      previous = point;
      previous_drawn = drawn;
    }
  });
  std::vector<TrailPoint> out;
  for (const auto& segments : per_drone) out.insert(out.end(), segments.begin(), segments.end());
  return out;
}

}  // namespace swan::render
