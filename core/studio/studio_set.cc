// The set around the subject: sky, ground or sea, and for the cluttered background a layout of
// textured props behind the subject's path (never between it and the camera, so the subject's
// mask is only ever occluded by the subject itself or, for the whale, the water).
#include <algorithm>
#include <cmath>

#include "core/studio/studio_subjects.h"

namespace swan::studio::internal {
namespace {

constexpr double kSkyRadiusM = 3000.0;
constexpr double kGroundHalfM = 1500.0;

SurfaceMesh SkyDome(const Eigen::Vector3d& center, int texture) {
  const auto profile = EllipsoidProfile(0.0, kSkyRadiusM, kSkyRadiusM, kSkyRadiusM, 33);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(center.x(), center.y(), 0.0);
  SurfaceMesh sky = TubeMesh(RigidTube(profile, pose), 48, 1.0, kSetPartId, texture);
  sky.lit = false;
  sky.grid_rows = sky.grid_cols = 0;
  return sky;
}

// v of the dome's texture: 0 straight down, 0.5 at the horizon, 1 at the zenith.
int SkyTexture(TextureSink& sink, const Eigen::Vector3f& horizon, const Eigen::Vector3f& zenith,
               const Eigen::Vector3f& below, double clouds, std::uint64_t seed) {
  const ValueNoise noise(seed, 24, 12);
  return sink.Add(PaintTexture(512, 256, [=](double u, double v) {
    if (v < 0.5) return Eigen::Vector3f(Mix(below, horizon, Step(0.44, 0.5, v)));
    const double height = (v - 0.5) * 2.0;
    Eigen::Vector3f c = Mix(horizon, zenith, std::pow(height, 0.6));
    if (clouds > 0.0) {
      const double n = noise.Fbm(u * 24.0, v * 12.0, 5);
      const double cover = Step(0.52, 0.68, n) * clouds * Step(0.0, 0.08, height);
      c = Mix(c, Eigen::Vector3f(0.96F, 0.96F, 0.97F) * static_cast<float>(0.85 + 0.3 * n), cover);
    }
    return c;
  }));
}

SurfaceMesh GroundPlane(const Eigen::Vector3d& center, double tile_m, int texture) {
  const Eigen::Vector3d origin(center.x() - kGroundHalfM, center.y() - kGroundHalfM, 0.0);
  const auto repeats = static_cast<float>(2.0 * kGroundHalfM / tile_m);
  return QuadMesh(origin, {2.0 * kGroundHalfM, 0.0, 0.0}, {0.0, 2.0 * kGroundHalfM, 0.0}, repeats,
                  repeats, texture);
}

Eigen::Vector3f RandomColor(Rng& rng) {
  // Saturated, varied colours: pick a hue and a value.
  const double hue = rng.Uniform01() * 6.0;
  const double value = rng.Uniform(0.35, 0.95);
  const double saturation = rng.Uniform(0.4, 0.95);
  const double f = hue - std::floor(hue);
  const double p = value * (1.0 - saturation);
  const double q = value * (1.0 - saturation * f);
  const double t = value * (1.0 - saturation * (1.0 - f));
  double r = value;
  double g = t;
  double b = p;
  switch (static_cast<int>(hue) % 6) {
    case 1:
      r = q, g = value, b = p;
      break;
    case 2:
      r = p, g = value, b = t;
      break;
    case 3:
      r = p, g = q, b = value;
      break;
    case 4:
      r = t, g = p, b = value;
      break;
    case 5:
      r = value, g = p, b = q;
      break;
    default:
      break;
  }
  return {static_cast<float>(r), static_cast<float>(g), static_cast<float>(b)};
}

// A patterned texture for props: checker, stripes, dots or blotches, in two random colours.
int PropTexture(TextureSink& sink, Rng& rng) {
  const Eigen::Vector3f a = RandomColor(rng);
  const Eigen::Vector3f b = RandomColor(rng);
  const auto kind = rng.UniformInt(4);
  const double frequency = std::floor(rng.Uniform(3.0, 9.0));
  const ValueNoise noise(rng.NextU64(), 8, 8);
  return sink.Add(PaintTexture(256, 256, [=](double u, double v) {
    double t = 0.0;
    switch (kind) {
      case 0:
        t = (static_cast<int>(std::floor(u * frequency)) +
             static_cast<int>(std::floor(v * frequency))) %
            2;
        break;
      case 1:
        t = Step(0.45, 0.55, 0.5 + 0.5 * std::sin(2.0 * M_PI * frequency * (u + 0.5 * v)));
        break;
      case 2: {
        const double du = u * frequency - std::floor(u * frequency) - 0.5;
        const double dv = v * frequency - std::floor(v * frequency) - 0.5;
        t = 1.0 - Step(0.25, 0.3, std::hypot(du, dv));
        break;
      }
      default:
        t = Step(0.45, 0.55, noise.Fbm(u * 8.0, v * 8.0, 4));
        break;
    }
    const double grain = 0.85 + 0.3 * noise.Fbm(u * 8.0 + 3.0, v * 8.0 + 5.0, 3);
    return Eigen::Vector3f(Mix(a, b, t) * static_cast<float>(grain));
  }));
}

int GroundTexture(TextureSink& sink, bool cluttered, std::uint64_t seed) {
  const ValueNoise noise(seed, 16, 16);
  if (!cluttered) {
    return sink.Add(PaintTexture(64, 64, [=](double u, double v) {
      return Eigen::Vector3f(Eigen::Vector3f(0.56F, 0.53F, 0.48F) *
                             static_cast<float>(0.96 + 0.08 * noise.Fbm(u * 4, v * 4, 2)));
    }));
  }
  // One 2 m tile: paving stones with grass in the joints.
  return sink.Add(PaintTexture(512, 512, [=](double u, double v) {
    const double su = u * 4.0 - std::floor(u * 4.0);
    const double sv = v * 4.0 - std::floor(v * 4.0);
    const double joint = std::min({su, 1.0 - su, sv, 1.0 - sv});
    const int cell =
        static_cast<int>(std::floor(u * 4.0)) * 7 + static_cast<int>(std::floor(v * 4.0)) * 3;
    const double shade = 0.75 + 0.25 * ((cell * 37) % 11) / 10.0;
    const double grain = noise.Fbm(u * 16.0, v * 16.0, 5);
    const Eigen::Vector3f stone =
        Eigen::Vector3f(0.62F, 0.58F, 0.52F) * static_cast<float>(shade * (0.75 + 0.5 * grain));
    const Eigen::Vector3f grass =
        Eigen::Vector3f(0.25F, 0.42F, 0.16F) * static_cast<float>(0.7 + 0.6 * grain);
    return Eigen::Vector3f(Mix(grass, stone, Step(0.03, 0.05, joint)));
  }));
}

int WaterTexture(TextureSink& sink, double waves, std::uint64_t seed) {
  const ValueNoise noise(seed, 16, 16);
  return sink.Add(PaintTexture(512, 512, [=](double u, double v) {
    const double swell = noise.Fbm(u * 4.0, v * 16.0, 5);
    const double ripple = noise.Fbm(u * 16.0 + 5.0, v * 16.0 + 9.0, 3);
    const Eigen::Vector3f deep(0.05F, 0.20F, 0.30F);
    const Eigen::Vector3f crest(0.25F, 0.45F, 0.55F);
    Eigen::Vector3f c = Mix(deep, crest, 0.5 + waves * (swell - 0.5) * 1.6);
    c = Mix(c, {0.85F, 0.9F, 0.92F}, waves * Step(0.7, 0.78, ripple * 0.6 + swell * 0.4));
    return c;
  }));
}

int WallTexture(TextureSink& sink, Rng& rng) {
  const Eigen::Vector3f brick = RandomColor(rng) * 0.8F;
  const ValueNoise noise(rng.NextU64(), 32, 32);
  // Posters: a few coloured rectangles over the bricks.
  struct Poster {
    double u0, v0, u1, v1;
    Eigen::Vector3f color;
    double stripes;
  };
  std::vector<Poster> posters;
  for (int k = 0; k < 5; ++k) {
    const double u0 = rng.Uniform(0.0, 0.85);
    const double v0 = rng.Uniform(0.15, 0.6);
    posters.push_back({u0, v0, u0 + rng.Uniform(0.05, 0.12), v0 + rng.Uniform(0.15, 0.3),
                       RandomColor(rng), std::floor(rng.Uniform(2.0, 8.0))});
  }
  return sink.Add(PaintTexture(1024, 256, [=](double u, double v) {
    const double row = v * 24.0;
    const double offset = (static_cast<int>(std::floor(row)) % 2) * 0.5;
    const double col = u * 48.0 + offset;
    const double mortar = std::min({row - std::floor(row), std::ceil(row) - row,
                                    (col - std::floor(col)) * 0.5, (std::ceil(col) - col) * 0.5});
    Eigen::Vector3f c = brick * static_cast<float>(0.75 + 0.5 * noise.Fbm(u * 32, v * 32, 3));
    c = Mix({0.75F, 0.73F, 0.7F}, c, Step(0.04, 0.08, mortar));
    for (const auto& p : posters) {
      if (u > p.u0 && u < p.u1 && v > p.v0 && v < p.v1) {
        const double s = 0.5 + 0.5 * std::sin(2 * M_PI * p.stripes * (v - p.v0) / (p.v1 - p.v0));
        c = Mix(p.color, {0.95F, 0.95F, 0.9F}, Step(0.6, 0.7, s));
      }
    }
    return c;
  }));
}

SurfaceMesh Rounded(const Eigen::Vector3d& center, double radius, double height, bool sphere,
                    double yaw, int texture) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  pose.translation() = center - Eigen::Vector3d(0.0, 0.0, 0.5 * height);
  std::vector<ProfileRing> profile;
  if (sphere) {
    profile = EllipsoidProfile(0.5 * height, 0.5 * height, radius, radius, 16);
  } else {
    const ProfileRing control[] = {{0.0, radius, radius}, {height, radius, radius}};
    profile = CappedProfile(control, 4, 0.02, 0.02, 2);
  }
  SurfaceMesh mesh = TubeMesh(RigidTube(profile, pose), 32, 1.0, kSetPartId, texture);
  mesh.grid_rows = mesh.grid_cols = 0;
  return mesh;
}

void AddLandProps(const Eigen::AlignedBox3d& extent, TextureSink& sink, Rng& rng,
                  std::vector<SurfaceMesh>& meshes) {
  std::vector<int> textures;
  for (int k = 0; k < 8; ++k) textures.push_back(PropTexture(sink, rng));
  const double depth = std::max(1.0, extent.sizes().y());
  const double x0 = extent.min().x() - 8.0;
  const double x1 = extent.max().x() + 8.0;
  const double y_front = extent.max().y() + 1.2;
  const double y_back = extent.max().y() + 3.0 + 2.0 * depth;
  const int count = static_cast<int>(std::clamp((x1 - x0) * 1.2, 12.0, 120.0));
  for (int k = 0; k < count; ++k) {
    const double x = rng.Uniform(x0, x1);
    const double y = rng.Uniform(y_front, y_back);
    const double size = rng.Uniform(0.3, 1.4);
    const int texture = textures[rng.UniformInt(textures.size())];
    const auto kind = rng.UniformInt(4);
    const double yaw = rng.Uniform(0.0, M_PI);
    if (kind == 0 || kind == 3) {
      const Eigen::Vector3d half(size * rng.Uniform(0.4, 1.0), size * rng.Uniform(0.4, 1.0),
                                 size * rng.Uniform(0.4, 1.2));
      meshes.push_back(BoxMesh({x, y, half.z()}, half, yaw, texture));
    } else if (kind == 1) {
      const double height = size * rng.Uniform(1.0, 3.0);
      meshes.push_back(Rounded({x, y, 0.5 * height}, 0.35 * size, height, false, yaw, texture));
    } else {
      meshes.push_back(Rounded({x, y, 0.5 * size}, 0.5 * size, size, true, yaw, texture));
    }
  }
  // A brick wall with posters behind everything.
  const int wall = WallTexture(sink, rng);
  const double wall_y = y_back + 2.0;
  const double wall_x0 = x0 - 20.0;
  const double wall_width = (x1 - x0) + 40.0;
  meshes.push_back(QuadMesh({wall_x0, wall_y, 0.0}, {wall_width, 0.0, 0.0}, {0.0, 0.0, 6.0},
                            static_cast<float>(wall_width / 24.0), 1.0F, wall));
  meshes.back().normals.assign(4, Eigen::Vector3f(0.0F, -1.0F, 0.0F));
}

void AddSeaProps(const Eigen::AlignedBox3d& extent, TextureSink& sink, Rng& rng,
                 std::vector<SurfaceMesh>& meshes) {
  const ValueNoise noise(rng.NextU64(), 16, 8);
  const int rock = sink.Add(PaintTexture(256, 256, [=](double u, double v) {
    const double n = noise.Fbm(u * 16.0, v * 8.0, 5);
    return Eigen::Vector3f(Eigen::Vector3f(0.35F, 0.32F, 0.3F) * static_cast<float>(0.5 + n));
  }));
  const int island = sink.Add(PaintTexture(256, 256, [=](double u, double v) {
    const double n = noise.Fbm(u * 16.0 + 3.0, v * 8.0, 5);
    const Eigen::Vector3f forest(0.18F, 0.32F, 0.15F);
    const Eigen::Vector3f cliff(0.5F, 0.45F, 0.38F);
    return Eigen::Vector3f(Mix(cliff, forest, Step(0.45, 0.55, v + 0.2 * (n - 0.5))) *
                           static_cast<float>(0.7 + 0.6 * n));
  }));
  const double width = std::max(10.0, extent.sizes().x());
  for (int k = 0; k < 9; ++k) {
    const double x = rng.Uniform(extent.min().x() - 2.0 * width, extent.max().x() + 2.0 * width);
    const double y = extent.max().y() + rng.Uniform(8.0, 60.0);
    const double r = rng.Uniform(0.8, 4.0);
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = Eigen::AngleAxisd(rng.Uniform(0.0, M_PI), Eigen::Vector3d::UnitZ()) *
                    Eigen::AngleAxisd(M_PI / 2.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
    pose.translation() = Eigen::Vector3d(x - 1.5 * r, y, 0.0);
    SurfaceMesh mesh =
        TubeMesh(RigidTube(EllipsoidProfile(1.5 * r, 1.5 * r, r * 0.8, r, 14, 0.7), pose), 24, 0.8,
                 kSetPartId, rock);
    mesh.grid_rows = mesh.grid_cols = 0;
    meshes.push_back(std::move(mesh));
  }
  for (int k = 0; k < 3; ++k) {
    const double x = rng.Uniform(extent.min().x() - 3.0 * width, extent.max().x() + 3.0 * width);
    const double y = extent.max().y() + rng.Uniform(250.0, 600.0);
    const double r = rng.Uniform(40.0, 120.0);
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = Eigen::AngleAxisd(M_PI / 2.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
    pose.translation() = Eigen::Vector3d(x - 2.0 * r, y, 0.0);
    SurfaceMesh mesh =
        TubeMesh(RigidTube(EllipsoidProfile(2.0 * r, 2.0 * r, 0.35 * r, r, 16, 0.6), pose), 32, 0.9,
                 kSetPartId, island);
    mesh.grid_rows = mesh.grid_cols = 0;
    meshes.push_back(std::move(mesh));
  }
}

}  // namespace

StudioSet BuildSet(StudioBackground background, Habitat habitat, const Eigen::AlignedBox3d& extent,
                   TextureSink& textures, Rng& rng) {
  StudioSet set;
  const Eigen::Vector3d center = extent.isEmpty() ? Eigen::Vector3d(Eigen::Vector3d::Zero())
                                                  : Eigen::Vector3d(extent.center());
  const bool sea = habitat == Habitat::kSea;
  const bool cluttered = background == StudioBackground::kCluttered;
  if (background == StudioBackground::kPlain) {
    set.clear_color =
        sea ? Eigen::Vector3f(0.80F, 0.84F, 0.88F) : Eigen::Vector3f(0.80F, 0.80F, 0.82F);
    if (sea) {
      // The whale needs its water line; at sea "plain" is flat water under a flat sky.
      const int water = textures.Add(
          PaintTexture(8, 8, [](double, double) { return Eigen::Vector3f(0.10F, 0.27F, 0.36F); }));
      set.meshes.push_back(GroundPlane(center, 8.0, water));
    }
    return set;
  }
  const std::uint64_t seed = rng.NextU64();
  const Eigen::Vector3f horizon =
      sea ? Eigen::Vector3f(0.80F, 0.86F, 0.90F) : Eigen::Vector3f(0.85F, 0.87F, 0.90F);
  const Eigen::Vector3f zenith(0.30F, 0.50F, 0.82F);
  const Eigen::Vector3f below =
      sea ? Eigen::Vector3f(0.2F, 0.35F, 0.42F) : Eigen::Vector3f(0.5F, 0.48F, 0.44F);
  set.clear_color = horizon;
  set.meshes.push_back(
      SkyDome(center, SkyTexture(textures, horizon, zenith, below, cluttered ? 1.0 : 0.0, seed)));
  if (sea) {
    set.meshes.push_back(GroundPlane(center, cluttered ? 6.0 : 9.0,
                                     WaterTexture(textures, cluttered ? 1.0 : 0.55, seed ^ 0x5EA)));
    if (cluttered) AddSeaProps(extent, textures, rng, set.meshes);
  } else {
    set.meshes.push_back(GroundPlane(center, cluttered ? 2.0 : 20.0,
                                     GroundTexture(textures, cluttered, seed ^ 0x6D)));
    if (cluttered) AddLandProps(extent, textures, rng, set.meshes);
  }
  return set;
}

}  // namespace swan::studio::internal
