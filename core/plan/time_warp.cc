#include "core/plan/time_warp.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

namespace swan::plan {
namespace {

// Scalar quintic Hermite interpolant over [0, h] from (0, v0, a0) to (d, v1, a1): c[0..5].
std::array<double, 6> HermiteCoefficients(double d, double v0, double a0, double v1, double a1,
                                          double h) {
  const double h2 = h * h;
  const double h3 = h2 * h;
  std::array<double, 6> c{};
  c[0] = 0.0;
  c[1] = v0;
  c[2] = 0.5 * a0;
  c[3] = (20.0 * d - (8.0 * v1 + 12.0 * v0) * h - (3.0 * a0 - a1) * h2) / (2.0 * h3);
  c[4] = (-30.0 * d + (14.0 * v1 + 16.0 * v0) * h + (3.0 * a0 - 2.0 * a1) * h2) / (2.0 * h3 * h);
  c[5] = (12.0 * d - 6.0 * (v1 + v0) * h - (a0 - a1) * h2) / (2.0 * h3 * h2);
  return c;
}

double Poly(const std::array<double, 6>& c, double x, int derivative) {
  double out = 0.0;
  for (int k = 5; k >= derivative; --k) {
    double coef = c[static_cast<std::size_t>(k)];
    for (int j = 0; j < derivative; ++j) coef *= k - j;
    out = out * x + coef;
  }
  return out;
}

// Samples of the derivative checked per piece for monotonicity.
constexpr int kMonotoneSamples = 16;

}  // namespace

TimeWarp TimeWarp::Uniform(int first_frame, int last_frame, double frame_duration_s) {
  assert(last_frame >= first_frame && frame_duration_s > 0.0);
  TimeWarp w;
  w.first_frame_ = first_frame;
  const int n = last_frame - first_frame + 1;
  w.time_s_.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) w.time_s_[static_cast<std::size_t>(i)] = i * frame_duration_s;
  w.rate_fps_.assign(static_cast<std::size_t>(n), 1.0 / frame_duration_s);
  w.rate_change_.assign(static_cast<std::size_t>(n), 0.0);
  return w;
}

Expected<TimeWarp> TimeWarp::FromKnots(int first_frame, std::vector<double> time_s,
                                       std::vector<double> rate_fps,
                                       std::vector<double> rate_change_fps2) {
  const std::size_t n = time_s.size();
  auto fail = [](const std::string& why) -> Expected<TimeWarp> {
    return MakeError(ErrorCode::kInvalidArgument, "time warp: " + why);
  };
  if (n == 0 || rate_fps.size() != n || rate_change_fps2.size() != n) {
    return fail("needs one time, rate and rate change per knot, at least one knot");
  }
  if (time_s[0] != 0.0) return fail("the first knot must be at formation time 0");
  for (std::size_t i = 0; i < n; ++i) {
    const std::string at = "knot " + std::to_string(i);
    if (!std::isfinite(time_s[i]) || !(rate_fps[i] > 0.0) || !std::isfinite(rate_fps[i]) ||
        !std::isfinite(rate_change_fps2[i])) {
      return fail(at + " has a non-finite value or a rate that is not positive");
    }
    if (i > 0 && !(time_s[i] > time_s[i - 1])) return fail(at + " is not after the one before");
  }
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double h = time_s[i + 1] - time_s[i];
    const auto c = HermiteCoefficients(1.0, rate_fps[i], rate_change_fps2[i], rate_fps[i + 1],
                                       rate_change_fps2[i + 1], h);
    for (int k = 0; k <= kMonotoneSamples; ++k) {
      if (!(Poly(c, h * k / kMonotoneSamples, 1) > 0.0)) {
        return fail("the map between frames " + std::to_string(first_frame + static_cast<int>(i)) +
                    " and " + std::to_string(first_frame + static_cast<int>(i) + 1) +
                    " is not increasing");
      }
    }
  }
  TimeWarp w;
  w.first_frame_ = first_frame;
  w.time_s_ = std::move(time_s);
  w.rate_fps_ = std::move(rate_fps);
  w.rate_change_ = std::move(rate_change_fps2);
  return w;
}

WarpState TimeWarp::At(double t_s) const {
  assert(!time_s_.empty());
  const std::size_t n = time_s_.size();
  if (n == 1 || t_s <= 0.0) {
    return {static_cast<double>(first_frame_), rate_fps_[0], rate_change_[0]};
  }
  if (t_s >= time_s_.back()) {
    return {static_cast<double>(LastFrame()), rate_fps_.back(), rate_change_.back()};
  }
  const auto it = std::upper_bound(time_s_.begin(), time_s_.end(), t_s);
  const std::size_t i = static_cast<std::size_t>(it - time_s_.begin()) - 1;
  const double h = time_s_[i + 1] - time_s_[i];
  const auto c = HermiteCoefficients(1.0, rate_fps_[i], rate_change_[i], rate_fps_[i + 1],
                                     rate_change_[i + 1], h);
  const double tau = t_s - time_s_[i];
  return {first_frame_ + static_cast<double>(i) + Poly(c, tau, 0), Poly(c, tau, 1),
          Poly(c, tau, 2)};
}

double TimeWarp::TimeAtFrame(double frame) const {
  assert(!time_s_.empty());
  const double rel = std::clamp(frame - first_frame_, 0.0, static_cast<double>(time_s_.size() - 1));
  const auto i = static_cast<std::size_t>(std::floor(rel));
  const double frac = rel - static_cast<double>(i);
  if (i + 1 >= time_s_.size() || frac == 0.0) return time_s_[std::min(i, time_s_.size() - 1)];
  const double h = time_s_[i + 1] - time_s_[i];
  const auto c = HermiteCoefficients(1.0, rate_fps_[i], rate_change_[i], rate_fps_[i + 1],
                                     rate_change_[i + 1], h);
  // Newton's method safeguarded by bisection on the increasing quintic.
  double lo = 0.0;
  double hi = h;
  double tau = frac * h;
  for (int it = 0; it < 60; ++it) {
    const double f = Poly(c, tau, 0) - frac;
    if (std::abs(f) < 1e-13) break;
    (f > 0.0 ? hi : lo) = tau;
    const double next = tau - f / Poly(c, tau, 1);
    tau = (next > lo && next < hi) ? next : 0.5 * (lo + hi);
  }
  return time_s_[i] + tau;
}

TimeWarp TimeWarp::Scaled(double factor) const {
  assert(factor > 0.0);
  TimeWarp w = *this;
  for (double& t : w.time_s_) t *= factor;
  for (double& r : w.rate_fps_) r /= factor;
  for (double& a : w.rate_change_) a /= factor * factor;
  return w;
}

std::string_view TempoConstraintName(TempoConstraint constraint) {
  switch (constraint) {
    case TempoConstraint::kSpeed:
      return "speed";
    case TempoConstraint::kVerticalSpeed:
      return "vertical speed";
    case TempoConstraint::kAcceleration:
      return "acceleration";
    case TempoConstraint::kClipPace:
      return "clip pace";
  }
  return "clip pace";
}

Expected<TempoPlan> PlanTempo(std::span<const MotionSample> samples, int samples_per_frame,
                              int first_frame, int last_frame, const TempoLimits& limits) {
  const int ns = samples_per_frame;
  if (ns < 2 || ns % 2 != 0 || last_frame < first_frame ||
      samples.size() != static_cast<std::size_t>((last_frame - first_frame) * ns + 1)) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "tempo: samples_per_frame must be even and >= 2, with one sample per step "
                     "over the frames");
  }
  const double kappa = limits.max_log_rate_change_per_s;
  const double accel_static = limits.accel_mps2 - limits.speed_mps * kappa;
  if (!(limits.speed_mps > 0.0) || !(limits.vertical_speed_mps > 0.0) || !(accel_static > 0.0) ||
      !(limits.max_rate_fps > 0.0) || kappa < 0.0 || limits.min_rate_fps < 0.0) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "tempo: limits must be positive and the acceleration must exceed speed x "
                     "the tempo change rate");
  }
  const std::size_t count = samples.size();
  const double du = 1.0 / ns;

  // 1. The largest rate each sample allows, and what sets it.
  std::vector<double> log_rate(count);
  std::vector<TempoConstraint> binding(count, TempoConstraint::kClipPace);
  for (std::size_t k = 0; k < count; ++k) {
    const MotionSample& s = samples[k];
    double r = limits.max_rate_fps;
    auto lower = [&](double candidate, TempoConstraint why) {
      if (candidate < r) r = candidate, binding[k] = why;
    };
    if (s.speed_mpf > 0.0) lower(limits.speed_mps / s.speed_mpf, TempoConstraint::kSpeed);
    if (s.vertical_speed_mpf > 0.0) {
      lower(limits.vertical_speed_mps / s.vertical_speed_mpf, TempoConstraint::kVerticalSpeed);
    }
    if (s.accel_mpf2 > 0.0) {
      lower(std::sqrt(accel_static / s.accel_mpf2), TempoConstraint::kAcceleration);
    }
    if (limits.min_rate_fps > 0.0 && r < limits.min_rate_fps * (1.0 - 1e-9)) {
      char buf[256];
      std::snprintf(buf, sizeof buf,
                    "at video frame %.2f the %s limit needs playback %.1f x slower than the "
                    "fastest accepted (%.1f x the slowest the artist accepts); raise "
                    "plan.max_slowdown or shrink the formation (plan.target_spacing_m)",
                    first_frame + static_cast<double>(k) * du,
                    std::string(TempoConstraintName(binding[k])).c_str(), limits.max_rate_fps / r,
                    limits.min_rate_fps / r);
      return MakeError(ErrorCode::kInfeasible, buf);
    }
    log_rate[k] = std::log(r);
  }

  // 2. |d ln r / dt| <= kappa: forward and backward passes; the time between two samples is at
  // least du / (the larger rate), which makes the step conservative.
  for (int pass = 0; pass < 2; ++pass) {
    for (std::size_t k = 0; k + 1 < count; ++k) {
      const double dt = du / std::exp(std::max(log_rate[k], log_rate[k + 1]));
      log_rate[k + 1] = std::min(log_rate[k + 1], log_rate[k] + kappa * dt);
    }
    for (std::size_t k = count - 1; k > 0; --k) {
      const double dt = du / std::exp(std::max(log_rate[k], log_rate[k - 1]));
      log_rate[k - 1] = std::min(log_rate[k - 1], log_rate[k] + kappa * dt);
    }
  }

  // 3. Erosion by one frame, then a cubic B-spline kernel of the same half width: each output
  // averages eroded values whose windows contain the output's own sample, so it stays below the
  // limit there; the kernel is C^2, so the result is too.
  const int w = ns;
  auto at = [&](const std::vector<double>& v, long k) {
    return v[static_cast<std::size_t>(std::clamp<long>(k, 0, static_cast<long>(count) - 1))];
  };
  std::vector<double> eroded(count);
  for (std::size_t k = 0; k < count; ++k) {
    double m = std::numeric_limits<double>::infinity();
    for (long j = -w; j <= w; ++j) m = std::min(m, at(log_rate, static_cast<long>(k) + j));
    eroded[k] = m;
  }
  std::vector<double> kernel(static_cast<std::size_t>(2 * w + 1));
  double kernel_sum = 0.0;
  for (int j = -w; j <= w; ++j) {
    const double x = 2.0 * std::abs(j) / w;  // B-spline support [-2, 2]
    const double b = x < 1.0 ? (4.0 - 6.0 * x * x + 3.0 * x * x * x) / 6.0
                             : (x < 2.0 ? (2.0 - x) * (2.0 - x) * (2.0 - x) / 6.0 : 0.0);
    kernel[static_cast<std::size_t>(j + w)] = b;
    kernel_sum += b;
  }
  std::vector<double> smooth(count);
  for (std::size_t k = 0; k < count; ++k) {
    double acc = 0.0;
    for (long j = -w; j <= w; ++j) {
      acc += kernel[static_cast<std::size_t>(j + w)] * at(eroded, static_cast<long>(k) + j);
    }
    smooth[k] = acc / kernel_sum;
  }

  // 4. Knots at every frame: times by Simpson's rule over 1/r, rates and their change
  // dr/dt = r dr/du = r^2 d ln r / du.
  const int frames = last_frame - first_frame + 1;
  std::vector<double> time_s(static_cast<std::size_t>(frames), 0.0);
  std::vector<double> rate(static_cast<std::size_t>(frames));
  std::vector<double> change(static_cast<std::size_t>(frames));
  for (int i = 0; i < frames; ++i) {
    const long k = static_cast<long>(i) * ns;
    const double r = std::exp(at(smooth, k));
    double dlog = 0.0;
    if (count > 1) {
      const long k0 = std::max<long>(0, k - 1);
      const long k1 = std::min<long>(static_cast<long>(count) - 1, k + 1);
      dlog = (at(smooth, k1) - at(smooth, k0)) / (static_cast<double>(k1 - k0) * du);
    }
    rate[static_cast<std::size_t>(i)] = r;
    change[static_cast<std::size_t>(i)] = r * r * dlog;
    if (i + 1 < frames) {
      double acc = 0.0;
      for (int j = 0; j <= ns; ++j) {
        const double weight = (j == 0 || j == ns) ? 1.0 : (j % 2 == 1 ? 4.0 : 2.0);
        acc += weight / std::exp(at(smooth, k + j));
      }
      time_s[static_cast<std::size_t>(i) + 1] =
          time_s[static_cast<std::size_t>(i)] + acc * du / 3.0;
    }
  }

  TempoPlan plan;
  auto warp =
      TimeWarp::FromKnots(first_frame, std::move(time_s), std::move(rate), std::move(change));
  if (!warp) return tl::unexpected<Error>(warp.error());
  plan.warp = std::move(*warp);
  const auto slowest =
      static_cast<std::size_t>(std::min_element(smooth.begin(), smooth.end()) - smooth.begin());
  // The constraint that set the limit nearest the slowest sample (the erosion moves the minimum
  // by up to a frame).
  std::size_t source = slowest;
  for (long j = -w; j <= w; ++j) {
    const long k = static_cast<long>(slowest) + j;
    if (k >= 0 && k < static_cast<long>(count) &&
        log_rate[static_cast<std::size_t>(k)] < log_rate[source]) {
      source = static_cast<std::size_t>(k);
    }
  }
  plan.binding = binding[source];
  plan.slowest_frame = first_frame + static_cast<double>(slowest) * du;
  plan.slowest_rate_fps = std::exp(smooth[slowest]);
  return plan;
}

}  // namespace swan::plan
