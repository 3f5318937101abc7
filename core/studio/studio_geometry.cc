#include "core/studio/studio_geometry.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "core/common/rng.h"

namespace swan::studio {
namespace {

double SignedPow(double value, double exponent) {
  return std::copysign(std::pow(std::abs(value), exponent), value);
}

double CatmullRom(double p0, double p1, double p2, double p3, double t) {
  const double t2 = t * t;
  const double t3 = t2 * t;
  return 0.5 * (2.0 * p1 + (-p0 + p2) * t + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * t2 +
                (-p0 + 3.0 * p1 - 3.0 * p2 + p3) * t3);
}

Eigen::Vector3d CatmullRom(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                           const Eigen::Vector3d& p2, const Eigen::Vector3d& p3, double t) {
  return {CatmullRom(p0.x(), p1.x(), p2.x(), p3.x(), t),
          CatmullRom(p0.y(), p1.y(), p2.y(), p3.y(), t),
          CatmullRom(p0.z(), p1.z(), p2.z(), p3.z(), t)};
}

double SmoothStep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

}  // namespace

std::optional<Eigen::Vector2d> ProjectToImage(const StudioCamera& camera,
                                              const Eigen::Vector3d& world, int width, int height) {
  const Eigen::Vector3d forward = (camera.target - camera.eye).normalized();
  const Eigen::Vector3d right = forward.cross(camera.up).normalized();
  const Eigen::Vector3d up = right.cross(forward);
  const Eigen::Vector3d d = world - camera.eye;
  const double depth = d.dot(forward);
  if (depth <= 0.0) return std::nullopt;
  const double focal = 0.5 * height / std::tan(0.5 * camera.vertical_fov_deg * M_PI / 180.0);
  return Eigen::Vector2d(0.5 * width + focal * d.dot(right) / depth,
                         0.5 * height - focal * d.dot(up) / depth);
}

SurfaceMesh TubeMesh(std::span<const TubeRing> rings, int segments, double exponent, int part_id,
                     int texture) {
  assert(rings.size() >= 2 && segments >= 3);
  SurfaceMesh mesh;
  mesh.part_id = part_id;
  mesh.texture = texture;
  const int rows = static_cast<int>(rings.size());
  const int cols = segments + 1;
  mesh.grid_rows = rows;
  mesh.grid_cols = cols;
  mesh.positions.resize(static_cast<std::size_t>(rows * cols));
  mesh.normals.resize(mesh.positions.size());
  mesh.uv.resize(mesh.positions.size());

  std::vector<double> cosines(static_cast<std::size_t>(cols));
  std::vector<double> sines(static_cast<std::size_t>(cols));
  for (int j = 0; j < cols; ++j) {
    const double t = 2.0 * M_PI * j / segments;
    cosines[static_cast<std::size_t>(j)] = SignedPow(std::cos(t), exponent);
    sines[static_cast<std::size_t>(j)] = SignedPow(std::sin(t), exponent);
  }
  std::vector<Eigen::Vector3d> points(mesh.positions.size());
  for (int k = 0; k < rows; ++k) {
    const TubeRing& ring = rings[static_cast<std::size_t>(k)];
    for (int j = 0; j < cols; ++j) {
      const auto jj = static_cast<std::size_t>(j % segments);
      const Eigen::Vector3d p = ring.center + ring.a * cosines[jj] * ring.axes.col(0) +
                                ring.b * sines[jj] * ring.axes.col(1);
      const auto index = static_cast<std::size_t>(k * cols + j);
      points[index] = p;
      mesh.positions[index] = p.cast<float>();
      mesh.uv[index] = Eigen::Vector2f(static_cast<float>(j) / static_cast<float>(segments),
                                       static_cast<float>(ring.v));
    }
  }
  // Normals from central differences on the grid: d/du wraps around the seam; d/dv is one-sided
  // at the ends. Poles take the tube direction.
  for (int k = 0; k < rows; ++k) {
    const TubeRing& ring = rings[static_cast<std::size_t>(k)];
    const bool pole = ring.a <= 1e-9 && ring.b <= 1e-9;
    for (int j = 0; j < cols; ++j) {
      const auto index = static_cast<std::size_t>(k * cols + j);
      Eigen::Vector3d normal;
      if (pole) {
        normal = (k == 0 ? -1.0 : 1.0) * ring.axes.col(2);
      } else {
        const int jp = (j + 1) % segments;
        const int jm = (j + segments - 1) % segments;
        const Eigen::Vector3d du = points[static_cast<std::size_t>(k * cols + jp)] -
                                   points[static_cast<std::size_t>(k * cols + jm)];
        const int kp = std::min(k + 1, rows - 1);
        const int km = std::max(k - 1, 0);
        const Eigen::Vector3d dv = points[static_cast<std::size_t>(kp * cols + j)] -
                                   points[static_cast<std::size_t>(km * cols + j)];
        normal = du.cross(dv);
        if (normal.squaredNorm() < 1e-24) {
          // A degenerate spot (a fold): fall back to the radial direction.
          normal = points[index] - ring.center;
        }
      }
      const double norm = normal.norm();
      mesh.normals[index] =
          norm > 0.0 ? Eigen::Vector3f((normal / norm).cast<float>()) : Eigen::Vector3f::UnitZ();
    }
  }
  mesh.indices.reserve(static_cast<std::size_t>((rows - 1) * segments * 6));
  for (int k = 0; k + 1 < rows; ++k) {
    for (int j = 0; j < segments; ++j) {
      const auto a = static_cast<std::uint32_t>(k * cols + j);
      const auto b = static_cast<std::uint32_t>(k * cols + j + 1);
      const auto c = static_cast<std::uint32_t>((k + 1) * cols + j + 1);
      const auto d = static_cast<std::uint32_t>((k + 1) * cols + j);
      mesh.indices.insert(mesh.indices.end(), {a, b, c, a, c, d});
    }
  }
  return mesh;
}

std::optional<Eigen::Vector3f> LocateOnGrid(const SurfaceMesh& mesh, const Eigen::Vector2f& uv) {
  if (mesh.grid_rows < 2 || mesh.grid_cols < 2) return std::nullopt;
  const int rows = mesh.grid_rows;
  const int cols = mesh.grid_cols;
  const int segments = cols - 1;
  float u = uv.x() - std::floor(uv.x());
  const float v_first = mesh.uv.front().y();
  const float v_last = mesh.uv[static_cast<std::size_t>((rows - 1) * cols)].y();
  const float v = std::clamp(uv.y(), v_first, v_last);
  // Row: the last ring whose v is <= v (rings are sorted by v).
  int k = 0;
  int lo = 0;
  int hi = rows - 1;
  while (hi - lo > 1) {
    const int mid = (lo + hi) / 2;
    if (mesh.uv[static_cast<std::size_t>(mid * cols)].y() <= v) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  k = lo;
  const float v0 = mesh.uv[static_cast<std::size_t>(k * cols)].y();
  const float v1 = mesh.uv[static_cast<std::size_t>((k + 1) * cols)].y();
  const float t = v1 > v0 ? std::clamp((v - v0) / (v1 - v0), 0.0F, 1.0F) : 0.0F;
  const float column = u * static_cast<float>(segments);
  const int j = std::min(static_cast<int>(std::floor(column)), segments - 1);
  const float s = std::clamp(column - static_cast<float>(j), 0.0F, 1.0F);
  auto at = [&](int row, int col) {
    return mesh.positions[static_cast<std::size_t>(row * cols + col)];
  };
  const Eigen::Vector3f a = at(k, j);
  const Eigen::Vector3f b = at(k, j + 1);
  const Eigen::Vector3f c = at(k + 1, j + 1);
  const Eigen::Vector3f d = at(k + 1, j);
  // Triangle (a, b, c) holds s >= t, triangle (a, c, d) holds t >= s; inside each the surface
  // coordinates are affine, exactly as the rasteriser interpolates them.
  if (s >= t) return Eigen::Vector3f(a + s * (b - a) + t * (c - b));
  return Eigen::Vector3f(a + s * (c - d) + t * (d - a));
}

std::optional<Eigen::Vector3f> LocateOnMesh(const SurfaceMesh& mesh, const Eigen::Vector2f& uv) {
  // Barycentric coordinates of uv in each (u, v) triangle; the first triangle that contains it
  // wins, else the one it lies least outside of.
  const Eigen::Vector2d p = uv.cast<double>();
  double best_outside = std::numeric_limits<double>::infinity();
  std::optional<Eigen::Vector3f> best;
  for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const std::uint32_t ia = mesh.indices[t];
    const std::uint32_t ib = mesh.indices[t + 1];
    const std::uint32_t ic = mesh.indices[t + 2];
    const Eigen::Vector2d a = mesh.uv[ia].cast<double>();
    const Eigen::Vector2d e1 = mesh.uv[ib].cast<double>() - a;
    const Eigen::Vector2d e2 = mesh.uv[ic].cast<double>() - a;
    const double det = e1.x() * e2.y() - e1.y() * e2.x();
    if (std::abs(det) < 1e-18) continue;  // degenerate in (u, v): the rasteriser shows no area
    const Eigen::Vector2d d = p - a;
    const double beta = (d.x() * e2.y() - d.y() * e2.x()) / det;
    const double gamma = (e1.x() * d.y() - e1.y() * d.x()) / det;
    const double alpha = 1.0 - beta - gamma;
    const double outside = std::max({0.0, -alpha, -beta, -gamma});
    if (outside < best_outside) {
      best_outside = outside;
      const double wa = std::clamp(alpha, 0.0, 1.0);
      const double wb = std::clamp(beta, 0.0, 1.0);
      const double wc = std::clamp(gamma, 0.0, 1.0);
      const double sum = wa + wb + wc;
      const Eigen::Vector3d point =
          (wa * mesh.positions[ia].cast<double>() + wb * mesh.positions[ib].cast<double>() +
           wc * mesh.positions[ic].cast<double>()) /
          sum;
      best = point.cast<float>();
      if (outside == 0.0) break;
    }
  }
  return best;
}

std::optional<Eigen::Vector3f> LocateOnSurface(const SurfaceMesh& mesh, const Eigen::Vector2f& uv) {
  if (mesh.grid_rows > 0 && mesh.grid_cols > 0) return LocateOnGrid(mesh, uv);
  return LocateOnMesh(mesh, uv);
}

std::vector<ProfileRing> CappedProfile(std::span<const ProfileRing> control, int rings,
                                       double cap_start, double cap_end, int cap_rings) {
  assert(control.size() >= 2 && rings >= 2 && cap_rings >= 1);
  const std::size_t n = control.size();
  const double s0 = control.front().s;
  const double s1 = control.back().s;
  auto sample = [&](double s, double ProfileRing::*field) {
    // Catmull-Rom over the control rings, by index within the bracketing interval.
    std::size_t i = 0;
    while (i + 2 < n && control[i + 1].s < s) ++i;
    const double span = control[i + 1].s - control[i].s;
    const double t = span > 0.0 ? std::clamp((s - control[i].s) / span, 0.0, 1.0) : 0.0;
    const double p1 = control[i].*field;
    const double p2 = control[i + 1].*field;
    const double p0 = i > 0 ? control[i - 1].*field : 2.0 * p1 - p2;
    const double p3 = i + 2 < n ? control[i + 2].*field : 2.0 * p2 - p1;
    return std::max(0.0, CatmullRom(p0, p1, p2, p3, t));
  };
  std::vector<ProfileRing> out;
  const ProfileRing first{s0, sample(s0, &ProfileRing::a), sample(s0, &ProfileRing::b)};
  const ProfileRing last{s1, sample(s1, &ProfileRing::a), sample(s1, &ProfileRing::b)};
  for (int c = cap_rings; c >= 1; --c) {
    const double phi = 0.5 * M_PI * c / cap_rings;
    out.push_back(
        {s0 - cap_start * std::sin(phi), first.a * std::cos(phi), first.b * std::cos(phi)});
  }
  for (int r = 0; r < rings; ++r) {
    const double s = s0 + (s1 - s0) * r / (rings - 1);
    out.push_back({s, sample(s, &ProfileRing::a), sample(s, &ProfileRing::b)});
  }
  for (int c = 1; c <= cap_rings; ++c) {
    const double phi = 0.5 * M_PI * c / cap_rings;
    out.push_back({s1 + cap_end * std::sin(phi), last.a * std::cos(phi), last.b * std::cos(phi)});
  }
  // Exact poles regardless of rounding.
  out.front().a = out.front().b = 0.0;
  out.back().a = out.back().b = 0.0;
  return out;
}

std::vector<ProfileRing> EllipsoidProfile(double center_s, double half_length, double a_max,
                                          double b_max, int rings, double shape) {
  assert(rings >= 3);
  std::vector<ProfileRing> out;
  out.reserve(static_cast<std::size_t>(rings));
  for (int k = 0; k < rings; ++k) {
    const double theta = M_PI * k / (rings - 1);
    const double radial = (k == 0 || k == rings - 1) ? 0.0 : std::pow(std::sin(theta), shape);
    out.push_back({center_s - half_length * std::cos(theta), a_max * radial, b_max * radial});
  }
  return out;
}

std::vector<TubeRing> RigidTube(std::span<const ProfileRing> profile,
                                const Eigen::Isometry3d& pose) {
  const double s_min = profile.front().s;
  const double s_max = profile.back().s;
  std::vector<TubeRing> rings;
  rings.reserve(profile.size());
  for (const auto& p : profile) {
    TubeRing ring;
    ring.center = pose * Eigen::Vector3d(0.0, 0.0, p.s);
    ring.axes = pose.linear();
    ring.a = p.a;
    ring.b = p.b;
    ring.v = s_max > s_min ? (p.s - s_min) / (s_max - s_min) : 0.0;
    rings.push_back(ring);
  }
  return rings;
}

Eigen::Matrix3d FrameAlong(const Eigen::Vector3d& direction, const Eigen::Vector3d& side,
                           const Eigen::Vector3d& fallback_side) {
  const Eigen::Vector3d z = direction.normalized();
  Eigen::Vector3d x = side - side.dot(z) * z;
  if (x.norm() < 1e-6 * std::max(1.0, side.norm())) {
    x = fallback_side - fallback_side.dot(z) * z;
  }
  if (x.norm() < 1e-9) x = z.unitOrthogonal();
  x.normalize();
  Eigen::Matrix3d frame;
  frame.col(0) = x;
  frame.col(1) = z.cross(x);
  frame.col(2) = z;
  return frame;
}

BoneChain ChainThrough(std::span<const Eigen::Vector3d> points, const Eigen::Vector3d& side,
                       const Eigen::Vector3d& fallback_side) {
  assert(points.size() >= 2);
  BoneChain chain;
  chain.points.assign(points.begin(), points.end());
  for (std::size_t i = 0; i + 1 < points.size(); ++i) {
    chain.frames.emplace_back(FrameAlong(points[i + 1] - points[i], side, fallback_side));
  }
  return chain;
}

std::vector<TubeRing> BentTube(std::span<const ProfileRing> profile, const BoneChain& chain,
                               std::span<const double> rest_lengths) {
  const std::size_t bones = chain.frames.size();
  assert(bones >= 1 && rest_lengths.size() == bones && chain.points.size() == bones + 1);
  std::vector<double> starts(bones + 1, 0.0);
  for (std::size_t i = 0; i < bones; ++i) starts[i + 1] = starts[i] + rest_lengths[i];
  const double s_min = profile.front().s;
  const double s_max = profile.back().s;
  auto point = [&](int i) {
    const int n = static_cast<int>(chain.points.size());
    if (i < 0) return Eigen::Vector3d(2.0 * chain.points[0] - chain.points[1]);
    if (i >= n) {
      return Eigen::Vector3d(2.0 * chain.points[static_cast<std::size_t>(n - 1)] -
                             chain.points[static_cast<std::size_t>(n - 2)]);
    }
    return chain.points[static_cast<std::size_t>(i)];
  };
  std::vector<TubeRing> rings;
  rings.reserve(profile.size());
  for (const auto& p : profile) {
    std::size_t bone = 0;
    while (bone + 1 < bones && p.s > starts[bone + 1]) ++bone;
    const double t = (p.s - starts[bone]) / std::max(rest_lengths[bone], 1e-9);
    TubeRing ring;
    const int i = static_cast<int>(bone);
    if (t < 0.0 || t > 1.0) {
      // Beyond the chain's ends: continue the end bone straight.
      ring.center = chain.points[bone] + t * (chain.points[bone + 1] - chain.points[bone]);
    } else {
      ring.center = CatmullRom(point(i - 1), point(i), point(i + 1), point(i + 2), t);
    }
    // Blend frames over half a bone on either side of each joint.
    Eigen::Quaterniond frame = chain.frames[bone];
    if (bone + 1 < bones && t > 0.5) {
      const double w = SmoothStep(t - 0.5);
      frame = chain.frames[bone].slerp(0.5 * w, chain.frames[bone + 1]);
    } else if (bone > 0 && t < 0.5) {
      const double w = SmoothStep(0.5 - t);
      frame = chain.frames[bone].slerp(0.5 * w, chain.frames[bone - 1]);
    }
    ring.axes = frame.normalized().toRotationMatrix();
    ring.a = p.a;
    ring.b = p.b;
    ring.v = s_max > s_min ? (p.s - s_min) / (s_max - s_min) : 0.0;
    rings.push_back(ring);
  }
  return rings;
}

SurfaceMesh QuadMesh(const Eigen::Vector3d& origin, const Eigen::Vector3d& edge_u,
                     const Eigen::Vector3d& edge_v, float repeat_u, float repeat_v, int texture) {
  SurfaceMesh mesh;
  mesh.texture = texture;
  const Eigen::Vector3f normal = edge_u.cross(edge_v).normalized().cast<float>();
  const Eigen::Vector3d corners[4] = {origin, origin + edge_u, origin + edge_u + edge_v,
                                      origin + edge_v};
  const Eigen::Vector2f uvs[4] = {
      {0.0F, 0.0F}, {repeat_u, 0.0F}, {repeat_u, repeat_v}, {0.0F, repeat_v}};
  for (int i = 0; i < 4; ++i) {
    mesh.positions.push_back(corners[i].cast<float>());
    mesh.normals.push_back(normal);
    mesh.uv.push_back(uvs[i]);
  }
  mesh.indices = {0, 1, 2, 0, 2, 3};
  return mesh;
}

SurfaceMesh BoxMesh(const Eigen::Vector3d& center, const Eigen::Vector3d& half, double yaw_rad,
                    int texture) {
  const Eigen::Matrix3d rotation =
      Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  SurfaceMesh box;
  box.texture = texture;
  // Each face: a normal axis and two in-face axes (u, v) with u x v = normal.
  const Eigen::Vector3d axes[3] = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                   Eigen::Vector3d::UnitZ()};
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign = -1; sign <= 1; sign += 2) {
      const Eigen::Vector3d n = sign * axes[axis];
      const Eigen::Vector3d u = axes[(axis + 1) % 3] * sign;
      const Eigen::Vector3d v = axes[(axis + 2) % 3];
      const double hn = half[axis];
      const double hu = half[(axis + 1) % 3];
      const double hv = half[(axis + 2) % 3];
      const Eigen::Vector3d origin = center + rotation * (n * hn - u * hu - v * hv);
      AppendMesh(QuadMesh(origin, rotation * (2.0 * hu * u), rotation * (2.0 * hv * v), 1.0F, 1.0F,
                          texture),
                 box);
    }
  }
  return box;
}

void AppendMesh(const SurfaceMesh& mesh, SurfaceMesh& into) {
  const auto base = static_cast<std::uint32_t>(into.positions.size());
  into.positions.insert(into.positions.end(), mesh.positions.begin(), mesh.positions.end());
  into.normals.insert(into.normals.end(), mesh.normals.begin(), mesh.normals.end());
  into.uv.insert(into.uv.end(), mesh.uv.begin(), mesh.uv.end());
  for (const auto index : mesh.indices) into.indices.push_back(base + index);
  into.grid_rows = 0;
  into.grid_cols = 0;
}

ValueNoise::ValueNoise(std::uint64_t seed, int period_x, int period_y)
    : period_x_(std::max(1, period_x)), period_y_(std::max(1, period_y)) {
  Rng rng(seed);
  lattice_.resize(static_cast<std::size_t>(period_x_) * static_cast<std::size_t>(period_y_));
  for (auto& value : lattice_) value = static_cast<float>(rng.Uniform01());
}

double ValueNoise::At(double x, double y) const {
  const double fx = std::floor(x);
  const double fy = std::floor(y);
  const double tx = SmoothStep(x - fx);
  const double ty = SmoothStep(y - fy);
  auto cell = [&](double cx, double cy) {
    auto wrap = [](long long value, int period) {
      const long long m = value % period;
      return static_cast<std::size_t>(m < 0 ? m + period : m);
    };
    const std::size_t ix = wrap(static_cast<long long>(cx), period_x_);
    const std::size_t iy = wrap(static_cast<long long>(cy), period_y_);
    return static_cast<double>(lattice_[iy * static_cast<std::size_t>(period_x_) + ix]);
  };
  const double top = cell(fx, fy) * (1.0 - tx) + cell(fx + 1.0, fy) * tx;
  const double bottom = cell(fx, fy + 1.0) * (1.0 - tx) + cell(fx + 1.0, fy + 1.0) * tx;
  return top * (1.0 - ty) + bottom * ty;
}

double ValueNoise::Fbm(double x, double y, int octaves) const {
  double sum = 0.0;
  double weight = 0.0;
  double amplitude = 1.0;
  double scale = 1.0;
  for (int o = 0; o < octaves; ++o) {
    // Offsets keep octaves from sampling the same lattice points; doubling keeps the period.
    sum += amplitude * At(x * scale + 17.0 * o, y * scale + 31.0 * o);
    weight += amplitude;
    amplitude *= 0.5;
    scale *= 2.0;
  }
  return weight > 0.0 ? sum / weight : 0.0;
}

cv::Mat PaintTexture(int width, int height,
                     const std::function<Eigen::Vector3f(double, double)>& albedo) {
  cv::Mat image(height, width, CV_8UC3);
  tbb::parallel_for(0, height, [&](int row) {
    auto* out = image.ptr<cv::Vec3b>(row);
    const double v = (row + 0.5) / height;
    for (int col = 0; col < width; ++col) {
      const double u = (col + 0.5) / width;
      const Eigen::Vector3f rgb = albedo(u, v).cwiseMax(0.0F).cwiseMin(1.0F);
      out[col] = cv::Vec3b(static_cast<unsigned char>(std::lround(rgb.z() * 255.0F)),
                           static_cast<unsigned char>(std::lround(rgb.y() * 255.0F)),
                           static_cast<unsigned char>(std::lround(rgb.x() * 255.0F)));
    }
  });
  return image;
}

}  // namespace swan::studio
