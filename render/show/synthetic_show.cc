#include "render/show/synthetic_show.h"

#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace swan::render {
namespace {

// Phase boundaries as fractions of the duration (see the header).
constexpr double kTakeoffStart = 0.04;
constexpr double kActiveStart = 0.2;
constexpr double kLateTakeoffStart = 0.4;
constexpr double kLateActiveStart = 0.5;
constexpr double kBlinkStart = 0.45;
constexpr double kTransitionStart = 0.55;
constexpr double kTransitionEnd = 0.6;
constexpr double kLandingStart = 0.8;
constexpr double kLandingEnd = 0.95;
// Seconds between LED keyframes in the active phase.
constexpr double kLedKeyframeIntervalS = 0.5;
// Formation: slots `spacing` apart on average need a sphere of area N * spacing^2; the factor
// leaves room for the breathing motion.
constexpr double kSphereRoomFactor = 1.2;
constexpr double kBreathingAmplitude = 0.1;
constexpr double kBreathingPeriodS = 6.0;
// Hue drift of the rainbow, turns per second.
constexpr double kHueDriftPerS = 0.05;
constexpr Rgb kOff = {0, 0, 0};
constexpr Rgb kSoftWhite = {110, 110, 125};
// Half-width of the central difference that gives the spline's velocities, seconds.
constexpr double kVelocityStepS = 1e-4;

enum class Role { kRegular, kSpare, kLate, kReassigned, kBlinker };

Role RoleOf(int k) {
  if (k % 20 == 19) return Role::kSpare;
  if (k % 20 == 17) return Role::kLate;
  if (k % 20 == 13) return Role::kReassigned;
  if (k % 9 == 4) return Role::kBlinker;
  return Role::kRegular;
}

// Quintic smoothstep: 0 -> 1 with zero first and second derivatives at both ends.
double SmootherStep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * x * (x * (6.0 * x - 15.0) + 10.0);
}

Rgb HueToRgb(double hue) {
  hue = hue - std::floor(hue);
  const double h6 = hue * 6.0;
  const double f = h6 - std::floor(h6);
  const auto level = [](double v) { return static_cast<std::uint8_t>(std::lround(255.0 * v)); };
  switch (static_cast<int>(h6) % 6) {
    case 0:
      return {255, level(f), 0};
    case 1:
      return {level(1.0 - f), 255, 0};
    case 2:
      return {0, 255, level(f)};
    case 3:
      return {0, level(1.0 - f), 255};
    case 4:
      return {level(f), 0, 255};
    default:
      return {255, 0, level(1.0 - f)};
  }
}

class Generator {
 public:
  explicit Generator(const SyntheticShowParams& p) : p_(p) {
    const int n = p.drone_count;
    columns_ = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
    rows_ = (n + columns_ - 1) / columns_;
    for (int k = 0; k < n; ++k) {
      if (RoleOf(k) != Role::kSpare) ++flying_;
    }
    radius_m_ = std::max(1.5 * p.spacing_m,
                         kSphereRoomFactor * p.spacing_m *
                             std::sqrt(static_cast<double>(flying_) / (4.0 * std::numbers::pi)));
    centre_ = Eigen::Vector3d(
        0.0, 0.0, radius_m_ * (1.0 + kBreathingAmplitude) + std::max(2.0, 2.0 * p.spacing_m));
  }

  Eigen::Vector3d Pad(int k) const {
    const int row = k / columns_;
    const int column = k % columns_;
    return {(column - 0.5 * (columns_ - 1)) * p_.spacing_m,
            (row - 0.5 * (rows_ - 1)) * p_.spacing_m, 0.0};
  }

  // Unit vector of Fibonacci-lattice slot j of flying_.
  Eigen::Vector3d SlotDirection(int slot) const {
    const double z = 1.0 - (2.0 * slot + 1.0) / flying_;
    const double ring = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double golden_angle = std::numbers::pi * (3.0 - std::sqrt(5.0));
    const double azimuth = golden_angle * slot;
    return {ring * std::cos(azimuth), ring * std::sin(azimuth), z};
  }

  Eigen::Vector3d Formation(const Eigen::Vector3d& direction, double t) const {
    const double turn = 2.0 * std::numbers::pi * t / p_.duration_s;
    const double breathing =
        1.0 + kBreathingAmplitude * std::sin(2.0 * std::numbers::pi * t / kBreathingPeriodS);
    return centre_ +
           radius_m_ * breathing * (Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ()) * direction);
  }

  struct Timeline {
    double takeoff_s, active_s, landing_s, ground_s;
  };

  Timeline TimelineOf(Role role) const {
    const double d = p_.duration_s;
    if (role == Role::kLate) {
      return {kLateTakeoffStart * d, kLateActiveStart * d, kLandingStart * d, kLandingEnd * d};
    }
    return {kTakeoffStart * d, kActiveStart * d, kLandingStart * d, kLandingEnd * d};
  }

  Eigen::Vector3d Position(const Eigen::Vector3d& pad, const Eigen::Vector3d& direction,
                           const Timeline& tl, double t) const {
    if (t <= tl.takeoff_s || t >= tl.ground_s) return pad;
    Eigen::Vector3d slot = Formation(direction, t);
    if (t < tl.active_s) {
      return pad + (slot - pad) * SmootherStep((t - tl.takeoff_s) / (tl.active_s - tl.takeoff_s));
    }
    if (t > tl.landing_s) {
      return slot + (pad - slot) * SmootherStep((t - tl.landing_s) / (tl.ground_s - tl.landing_s));
    }
    return slot;
  }

  DroneTrack Drone(int k, int slot) const {
    DroneTrack track;
    track.pad_m = Pad(k);
    const Role role = RoleOf(k);
    const double d = p_.duration_s;
    if (role == Role::kSpare) {
      track.path = PiecewisePolynomial::Constant(track.pad_m, 0.0, d, 3);
      return track;
    }
    const Eigen::Vector3d direction = SlotDirection(slot);
    const Timeline tl = TimelineOf(role);
    track.path = Spline([&](double t) { return Position(track.pad_m, direction, tl, t); });

    if (role == Role::kReassigned) {
      track.phases = {{tl.takeoff_s, tl.active_s, FlightPhase::kTakeoff},
                      {tl.active_s, kTransitionStart * d, FlightPhase::kActive},
                      {kTransitionStart * d, kTransitionEnd * d, FlightPhase::kTransition},
                      {kTransitionEnd * d, tl.landing_s, FlightPhase::kActive},
                      {tl.landing_s, tl.ground_s, FlightPhase::kLanding}};
    } else {
      track.phases = {{tl.takeoff_s, tl.active_s, FlightPhase::kTakeoff},
                      {tl.active_s, tl.landing_s, FlightPhase::kActive},
                      {tl.landing_s, tl.ground_s, FlightPhase::kLanding}};
    }

    auto& keys = track.leds.keyframes;
    keys.push_back({0.0, kOff});
    keys.push_back({tl.takeoff_s, kOff});
    keys.push_back({tl.takeoff_s, kSoftWhite});
    double dark_begin = 0.0;
    double dark_end = 0.0;
    if (role == Role::kBlinker) {
      dark_begin = kBlinkStart * d;
      dark_end = kTransitionEnd * d;
    } else if (role == Role::kReassigned) {
      dark_begin = kTransitionStart * d;
      dark_end = kTransitionEnd * d;
    }
    const double latitude_hue = 0.4 * (direction.z() + 1.0);
    const auto colour_at = [&](double t) {
      if (t >= dark_begin && t < dark_end) return kOff;
      return HueToRgb(latitude_hue + kHueDriftPerS * t);
    };
    keys.push_back({tl.active_s, kSoftWhite});
    const bool has_dark_span = dark_end > dark_begin;
    bool dark_emitted = false;
    const int steps =
        static_cast<int>(std::ceil((tl.landing_s - tl.active_s) / kLedKeyframeIntervalS));
    for (int i = 0; i < steps; ++i) {
      const double t = tl.active_s + i * kLedKeyframeIntervalS;
      if (has_dark_span && !dark_emitted && t >= dark_begin) {
        // Instantaneous switches: two keyframes at the same time at each end of the dark span.
        keys.push_back({dark_begin, colour_at(dark_begin - kVelocityStepS)});
        keys.push_back({dark_begin, kOff});
        keys.push_back({dark_end, kOff});
        keys.push_back({dark_end, colour_at(dark_end)});
        dark_emitted = true;
      }
      if (has_dark_span && t >= dark_begin && t <= dark_end) continue;
      keys.push_back({t, colour_at(t)});
    }
    keys.push_back({tl.landing_s, colour_at(tl.landing_s)});
    keys.push_back({tl.landing_s, kSoftWhite});
    keys.push_back({tl.ground_s, kSoftWhite});
    keys.push_back({tl.ground_s, kOff});
    return track;
  }

  int Flying() const { return flying_; }

 private:
  template <typename Motion>
  PiecewisePolynomial Spline(const Motion& motion) const {
    const int pieces =
        std::max(1, static_cast<int>(std::ceil(p_.duration_s / p_.sample_interval_s)));
    const double h = p_.duration_s / pieces;
    std::vector<double> breakpoints(static_cast<std::size_t>(pieces) + 1);
    for (int i = 0; i <= pieces; ++i) breakpoints[i] = i * h;
    breakpoints.back() = p_.duration_s;
    const auto velocity = [&](double t) -> Eigen::Vector3d {
      return (motion(t + kVelocityStepS) - motion(t - kVelocityStepS)) / (2.0 * kVelocityStepS);
    };
    std::vector<double> coefficients(static_cast<std::size_t>(pieces) * 3 * 4);
    Eigen::Vector3d p0 = motion(0.0);
    Eigen::Vector3d v0 = velocity(0.0);
    for (int i = 0; i < pieces; ++i) {
      const Eigen::Vector3d p1 = motion(breakpoints[i + 1]);
      const Eigen::Vector3d v1 = velocity(breakpoints[i + 1]);
      for (int a = 0; a < 3; ++a) {
        const std::size_t base = (static_cast<std::size_t>(i) * 3 + a) * 4;
        coefficients[base] = p0[a];
        coefficients[base + 1] = v0[a];
        coefficients[base + 2] = (3.0 * (p1[a] - p0[a]) - (2.0 * v0[a] + v1[a]) * h) / (h * h);
        coefficients[base + 3] = (2.0 * (p0[a] - p1[a]) + (v0[a] + v1[a]) * h) / (h * h * h);
      }
      p0 = p1;
      v0 = v1;
    }
    return PiecewisePolynomial(3, std::move(breakpoints), std::move(coefficients));
  }

  SyntheticShowParams p_;
  int columns_ = 1;
  int rows_ = 1;
  int flying_ = 0;
  double radius_m_ = 1.0;
  Eigen::Vector3d centre_ = Eigen::Vector3d::Zero();
};

Expected<void> CheckRange(const char* field, double value, double min, double max) {
  if (std::isfinite(value) && value >= min && value <= max) return {};
  return MakeError(ErrorCode::kInvalidParams,
                   std::string("synthetic show ") + field + " = " + std::to_string(value) +
                       " is outside [" + std::to_string(min) + ", " + std::to_string(max) + "]");
}

}  // namespace

Expected<void> SyntheticShowParams::Validate() const {
  if (auto ok = CheckRange("drone_count", drone_count, 1, 100000); !ok) return ok;
  if (auto ok = CheckRange("duration_s", duration_s, 4.0, 3600.0); !ok) return ok;
  if (auto ok = CheckRange("spacing_m", spacing_m, 0.1, 100.0); !ok) return ok;
  return CheckRange("sample_interval_s", sample_interval_s, 0.01, 10.0);
}

Expected<Show> MakeSyntheticShow(const SyntheticShowParams& params) {
  if (auto ok = params.Validate(); !ok) return tl::unexpected(ok.error());
  const Generator generator(params);
  Show show;
  show.duration_s = params.duration_s;
  show.vehicle_preset = "synthetic";
  show.plane = ShowPlane::kVertical;
  show.drones.resize(static_cast<std::size_t>(params.drone_count));
  // Slot j goes to the j-th flying drone, so slots cover the sphere evenly whatever the roles.
  std::vector<int> slots(show.drones.size(), 0);
  int next_slot = 0;
  for (int k = 0; k < params.drone_count; ++k) {
    if (RoleOf(k) != Role::kSpare) slots[k] = next_slot++;
  }
  tbb::parallel_for(0, params.drone_count,
                    [&](int k) { show.drones[k] = generator.Drone(k, slots[k]); });
  return show;
}

}  // namespace swan::render
