// The formation's time map (issue 27, "local time scaling"): a monotone, C^2 map from formation
// time t (seconds from the formation's first video frame) to video time u (frames), and the
// tempo planner that chooses it.
//
// The show plays the clip slower only where the formation's motion needs it. With rate
// r = du/dt (video frames per show second), a point X(u) of the formation (metres) moves at
// x' = X_u r and accelerates at x'' = X_uu r^2 + X_u dr/dt, so, per video instant, the fastest
// rate that keeps every point within the limits is
//   r <= V / max|X_u|,   r <= V_z / max|X_u,z|,   r^2 <= (A - V kappa) / max|X_uu|,
// where kappa bounds |d ln r / dt| (how fast the tempo may change, so motion still reads
// naturally) and V kappa is the acceleration budget that change takes (|X_u dr/dt| =
// |x'| |d ln r/dt| <= V kappa). This is the time-optimal parameterisation of TOPP-RA's kind for
// the formation as a whole, with the tempo change bounded instead of bang-bang: the largest
// rate under those limits is made kappa-Lipschitz in ln r by a forward and a backward pass,
// eroded by one video frame and smoothed by a cubic B-spline kernel no wider than the erosion
// (so the result stays below the limit everywhere and is C^2).
//
// The warp is stored at every video frame as a knot (formation time, rate, rate change); between
// knots u(t) is the quintic Hermite interpolant of those three values, so u is C^2 in t and a
// formation path X(u(t)) is C^2 in show time when X is.
#pragma once

#include <span>
#include <string_view>
#include <vector>

#include "core/common/error.h"

namespace swan::plan {

// u, du/dt and d^2u/dt^2 of the warp at one formation time.
struct WarpState {
  double frame = 0.0;
  double rate_fps = 0.0;
  double rate_change_fps2 = 0.0;
};

class TimeWarp {
 public:
  TimeWarp() = default;

  // Uniform playback: frame = first_frame + t / frame_duration_s over [first_frame, last_frame]
  // (last_frame >= first_frame, frame_duration_s > 0).
  static TimeWarp Uniform(int first_frame, int last_frame, double frame_duration_s);
  // Knots at frames first_frame + i: time_s strictly increasing from 0, rate_fps > 0 and finite
  // rate changes, all of one size >= 1. kInvalidArgument naming the knot otherwise, or when the
  // quintic between two knots is not increasing (rates that change too fast for the spacing).
  static Expected<TimeWarp> FromKnots(int first_frame, std::vector<double> time_s,
                                      std::vector<double> rate_fps,
                                      std::vector<double> rate_change_fps2);

  [[nodiscard]] bool Empty() const { return time_s_.empty(); }
  [[nodiscard]] int FirstFrame() const { return first_frame_; }
  [[nodiscard]] int LastFrame() const {
    return first_frame_ + static_cast<int>(time_s_.size()) - 1;
  }
  // Formation time of the last frame.
  [[nodiscard]] double Duration() const { return time_s_.empty() ? 0.0 : time_s_.back(); }
  // Formation time of `frame`, clamped to [FirstFrame, LastFrame]; exact at integer frames,
  // by Newton's method on the quintic between them.
  [[nodiscard]] double TimeAtFrame(double frame) const;
  // The warp at formation time t, clamped to [0, Duration] (rates of the nearest end outside).
  [[nodiscard]] WarpState At(double t_s) const;
  // The same map played `factor` (> 0) times slower.
  [[nodiscard]] TimeWarp Scaled(double factor) const;

  [[nodiscard]] const std::vector<double>& KnotTimes() const { return time_s_; }
  [[nodiscard]] const std::vector<double>& KnotRates() const { return rate_fps_; }
  [[nodiscard]] const std::vector<double>& KnotRateChanges() const { return rate_change_; }

 private:
  int first_frame_ = 0;
  std::vector<double> time_s_;
  std::vector<double> rate_fps_;
  std::vector<double> rate_change_;
};

// The formation's largest motion at one video instant, over every point active there: speed
// ||X_u|| (metres per frame), vertical speed |X_u,z| and acceleration ||X_uu|| (metres per
// frame^2).
struct MotionSample {
  double speed_mpf = 0.0;
  double vertical_speed_mpf = 0.0;
  double accel_mpf2 = 0.0;
};

struct TempoLimits {
  double speed_mps = 0.0;
  double vertical_speed_mps = 0.0;
  double accel_mps2 = 0.0;
  // The fastest playback (the clip's own frame rate: never faster than the source).
  double max_rate_fps = 0.0;
  // The slowest playback the artist accepts (0: any).
  double min_rate_fps = 0.0;
  // kappa: the largest |d ln r / dt| (1/s).
  double max_log_rate_change_per_s = 0.25;
};

// What set the tempo where the show plays slowest.
enum class TempoConstraint { kSpeed, kVerticalSpeed, kAcceleration, kClipPace };
std::string_view TempoConstraintName(TempoConstraint constraint);

struct TempoPlan {
  TimeWarp warp;
  TempoConstraint binding = TempoConstraint::kClipPace;
  double slowest_frame = 0.0;     // video frame (fractional) of the slowest playback
  double slowest_rate_fps = 0.0;  // the rate there
};

// Plans the warp over frames [first_frame, last_frame] from `samples` taken at
// first_frame + k / samples_per_frame (k = 0 .. (last - first) * samples_per_frame; an even
// samples_per_frame >= 2). Fails with kInvalidArgument for inconsistent inputs or limits
// (A <= V kappa), and kInfeasible when somewhere the limits need a rate below min_rate_fps (the
// message gives the frame and the slowdown needed).
Expected<TempoPlan> PlanTempo(std::span<const MotionSample> samples, int samples_per_frame,
                              int first_frame, int last_frame, const TempoLimits& limits);

}  // namespace swan::plan
