// What the show renderer draws, computed on the CPU without GL: the options, the show's extent,
// and each drone's position and colour at a time. ShowRenderer (show_renderer.h) uploads these;
// tests can check them directly.
//
// Units and frames: world metres (DESIGN.md §5), show time in seconds, colours linear in [0, 1]
// (LED RGB / 255).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string_view>
#include <vector>

#include "core/common/error.h"
#include "core/model/show.h"
#include "render/camera.h"

namespace swan::render {

// Which drones are drawn, and in which colour.
enum class DroneStyle {
  // Only drones whose LEDs are on, glowing in their LED colour: what the audience sees at night.
  kLit,
  // As kLit, plus the drones whose LEDs are off as small dark bodies without glow.
  kLitAndDark,
  // Every drone glows, as in the bottom row of the SWAN paper's Figure 2 (the swarm mechanics):
  // active drones with LEDs on in their LED colour; drones taking off (newly allocated) green;
  // drones in transition (reassigned) white; idle drones (on the ground, landing, or active with
  // LEDs off) dim grey.
  kAllocation,
};

// "lit", "lit-and-dark", "allocation".
[[nodiscard]] std::string_view DroneStyleName(DroneStyle style);
// The inverse of DroneStyleName; kInvalidArgument quoting the name and listing the valid ones.
[[nodiscard]] Expected<DroneStyle> ParseDroneStyle(std::string_view name);

struct ShowRenderOptions {
  DroneStyle drone_style = DroneStyle::kLit;
  // Radius of a drone's lit body in world metres, (0, 10]. Drawn at least
  // min_drone_radius_px on screen so that distant drones never vanish.
  double drone_radius_m = 0.12;
  // Smallest on-screen body radius in pixels, [0.5, 64].
  double min_drone_radius_px = 1.6;
  // Radius of the glow halo as a multiple of the body radius, [1, 16].
  double glow_radius_factor = 4.0;
  // Brightness of the halo at the body's edge, relative to the LED colour (0: no glow), [0, 4].
  double glow_strength = 0.7;
  // The ground (a dark plane fading into the horizon), the pads, and the flight volume box.
  bool show_ground = true;
  bool show_pads = true;
  bool show_volume = true;
  // The box drawn as the flight volume; without one, the show's bounds (ShowBounds).
  std::optional<Bounds> volume;
  // Trails: each drawn drone's path over the last trail_s seconds, fading with age (0: none),
  // [0, 60] s, as trail_samples points, [2, 256].
  double trail_s = 0.0;
  int trail_samples = 16;

  // kInvalidParams naming the field, its value and its range (also for an invalid volume box).
  [[nodiscard]] Expected<void> Validate() const;
};

// One drone as drawn.
struct DroneInstance {
  int drone = 0;                                       // index into Show::drones
  Eigen::Vector3f position = Eigen::Vector3f::Zero();  // world metres
  Eigen::Vector3f colour = Eigen::Vector3f::Zero();    // linear RGB in [0, 1]
  bool glows = true;                                   // false: a dark body without halo
};

// The smallest box containing every pad and every drone's path over [0, duration_s] (each
// piece sampled at its ends and at interior points, so a box within a few centimetres of the
// true extent for smooth trajectories), with z_min at most 0 (the ground). A show without drones
// gives the box around the origin.
[[nodiscard]] Bounds ShowBounds(const Show& show);

// The drones to draw at time `t` under `options`: first every dark body (kLitAndDark), then every
// glowing drone, each group in drone order. Positions are evaluated in parallel; the result does
// not depend on the number of threads.
[[nodiscard]] std::vector<DroneInstance> DroneInstancesAt(const Show& show, double t,
                                                          const ShowRenderOptions& options);

// How one drone looks at a time.
struct DroneLook {
  Eigen::Vector3f colour = Eigen::Vector3f::Zero();  // linear RGB in [0, 1]
  bool glows = true;                                 // false: a dark body without halo
};

// How `drone` is drawn at `t` in `style` (the rules of DroneStyle), or std::nullopt when the
// style hides it.
[[nodiscard]] std::optional<DroneLook> DroneLookAt(const DroneTrack& drone, double t,
                                                   DroneStyle style);

// One end of a trail segment.
struct TrailPoint {
  Eigen::Vector3f position = Eigen::Vector3f::Zero();  // world metres
  Eigen::Vector4f rgba = Eigen::Vector4f::Zero();      // linear RGB and opacity in [0, 1]
};

// The trails at `t` as line segments (consecutive pairs of points): for each drone, its path at
// options.trail_samples times evenly spread over [t - trail_s, t] (clamped to the show's
// start), a segment wherever the drone is drawn (DroneLookAt, glowing) at both ends, in the
// colour of its newer end, with opacity rising linearly from 0 at the oldest sample. Empty when
// trail_s is 0. Drone order; independent of the thread count.
[[nodiscard]] std::vector<TrailPoint> TrailSegmentsAt(const Show& show, double t,
                                                      const ShowRenderOptions& options);

}  // namespace swan::render
