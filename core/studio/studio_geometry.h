// Geometry of studio scenes: a plain pinhole camera, world-space triangle meshes with surface
// coordinates, tubes built from cross-section rings, and procedural textures.
//
// Frames and units (DESIGN.md section 5): world coordinates are right-handed with z up, in
// metres; the audience side is negative y. Surface coordinates (u, v) are dimensionless: for a
// subject part both lie in [0, 1], u runs around a tube (the seam u = 0 and u = 1 is the same
// material line) and v along it, and a fixed (part, u, v) names the same material point in every
// frame, which is what the ground-truth surface maps record.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <span>
#include <vector>

namespace swan::studio {

// A pinhole camera, the core's counterpart of render::Camera (which core may not include): the
// renderer copies these fields across one to one.
struct StudioCamera {
  Eigen::Vector3d eye = Eigen::Vector3d(0.0, -6.0, 1.2);    // metres, world
  Eigen::Vector3d target = Eigen::Vector3d(0.0, 0.0, 1.0);  // point looked at, world
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();            // approximate up
  double vertical_fov_deg = 40.0;                           // full vertical angle, (0, 180)
  double near_m = 0.1;                                      // > 0
  double far_m = 1000.0;                                    // > near_m
};

// Projects a world point into a width x height image seen by `camera`, with the pixel convention
// of render/camera.h (x right, y down, origin at the top-left corner, pixel (i, j) centred at
// (i + 0.5, j + 0.5)) and the same pinhole as render::ProjectToPixel, for code in core that scores
// against ground truth. nullopt for a point at or behind the eye plane.
[[nodiscard]] std::optional<Eigen::Vector2d> ProjectToImage(const StudioCamera& camera,
                                                            const Eigen::Vector3d& world, int width,
                                                            int height);

// Part id of everything that is not the subject (ground, sky, props, water).
inline constexpr int kSetPartId = 0;

// A triangle mesh in world coordinates. When grid_rows and grid_cols are positive the vertices
// form a grid_rows x grid_cols row-major grid (row = ring along v, column = step around u, the
// last column repeating the first at u = 1) triangulated as TubeMesh documents; LocateOnGrid
// relies on that.
struct SurfaceMesh {
  int part_id = kSetPartId;  // >= 1 for subject parts; kSetPartId for the set
  int texture = -1;          // index into the scene's textures; -1: plain white
  bool lit = true;           // false: drawn with its albedo only (sky)
  // A decal (contact shadow, foam) lies on another surface: it is blended over what is drawn
  // (alpha = opacity, fading out radially from the centre of its [0, 1]^2 texture square), writes
  // no depth and takes no part in ground truth. Decals are always set meshes.
  bool decal = false;
  float opacity = 1.0F;
  int grid_rows = 0;
  int grid_cols = 0;
  std::vector<Eigen::Vector3f> positions;  // metres, world
  std::vector<Eigen::Vector3f> normals;    // unit, pointing out of the surface
  // Subject parts: the surface coordinates in [0, 1]^2, also used as texture coordinates. Set
  // meshes: texture coordinates only, which may exceed [0, 1] (textures repeat).
  std::vector<Eigen::Vector2f> uv;
  std::vector<std::uint32_t> indices;  // triangles, counter-clockwise seen from outside
};

// An albedo image sampled with (u, v): column = u * width, row = v * height (row 0 at v = 0),
// 8-bit BGR. Both directions repeat.
struct SurfaceTexture {
  cv::Mat bgr;  // CV_8UC3
};

// One cross-section of a tube: the superellipse center + a * cos^e(t) * axes.col(0) +
// b * sin^e(t) * axes.col(1) for t = 2 pi u, where axes.col(2) is the tube's direction at this
// ring (axes is a rotation). v is the ring's surface coordinate (non-decreasing along the tube).
struct TubeRing {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  double a = 0.0;  // metres, >= 0
  double b = 0.0;  // metres, >= 0
  double v = 0.0;
};

// A grid mesh through `rings` (at least 2) with `segments` (>= 3) steps around each: vertex
// (k, j) lies on ring k at u = j / segments. exponent = 1 gives ellipses; below 1 the section
// becomes boxier (a superellipse). A ring with a = b = 0 is a pole; its normal is the tube
// direction (out of the end). Normals elsewhere come from the grid's own derivatives, so they
// follow any bending. Cell (k, j) is split along the diagonal (k, j)-(k+1, j+1).
[[nodiscard]] SurfaceMesh TubeMesh(std::span<const TubeRing> rings, int segments, double exponent,
                                   int part_id, int texture);

// The world point of a grid mesh at surface coordinates `uv` (u taken modulo 1, v clamped to the
// mesh's range), interpolated on the very triangle the rasteriser draws there, so the renderer's
// (u, v) at a pixel and this point agree exactly. nullopt for a mesh without a grid.
[[nodiscard]] std::optional<Eigen::Vector3f> LocateOnGrid(const SurfaceMesh& mesh,
                                                          const Eigen::Vector2f& uv);

// The world point of any mesh at surface coordinates `uv`: for a mesh without a grid, the point
// with these coordinates on the triangle whose (u, v) triangle contains `uv` (barycentric
// interpolation, as the rasteriser interpolates them), the first such triangle in index order
// where (u, v) triangles overlap; a `uv` just outside every triangle (quantisation) goes to the
// nearest one. Grid meshes use LocateOnGrid. nullopt for a mesh without triangles. A linear scan:
// O(triangles) per call.
[[nodiscard]] std::optional<Eigen::Vector3f> LocateOnMesh(const SurfaceMesh& mesh,
                                                          const Eigen::Vector2f& uv);
// LocateOnGrid for a grid mesh, LocateOnMesh otherwise.
[[nodiscard]] std::optional<Eigen::Vector3f> LocateOnSurface(const SurfaceMesh& mesh,
                                                             const Eigen::Vector2f& uv);

// The rest-shape profile of a tube: ring positions along the tube's own axis (metres from its
// start) and semi-axes. Rounded ends: CappedProfile adds `cap_rings` rings on a quarter ellipse at
// each end, the last at a = b = 0.
struct ProfileRing {
  double s = 0.0;  // metres along the tube's axis from its start
  double a = 0.0;
  double b = 0.0;
};

// Samples a smooth profile given by `control` (at least 2 rings, s increasing) at `rings` evenly
// spaced positions (Catmull-Rom in a and b), then adds rounded caps of length cap_start and
// cap_end (metres beyond the first and last control s). v of the result runs from 0 at the start
// pole to 1 at the end pole, proportional to s.
[[nodiscard]] std::vector<ProfileRing> CappedProfile(std::span<const ProfileRing> control,
                                                     int rings, double cap_start, double cap_end,
                                                     int cap_rings);

// An ellipsoid-like profile from pole to pole: s = center_s - half_length * cos(theta),
// a = a_max * sin(theta)^shape, b = b_max * sin(theta)^shape for theta in [0, pi] at `rings`
// rings (shape 1: an ellipsoid; below 1: blunter ends). v runs 0..1 with s.
[[nodiscard]] std::vector<ProfileRing> EllipsoidProfile(double center_s, double half_length,
                                                        double a_max, double b_max, int rings,
                                                        double shape = 1.0);

// A rigid tube: the profile laid along +z of `pose` (its local frame), axes = pose's rotation.
[[nodiscard]] std::vector<TubeRing> RigidTube(std::span<const ProfileRing> profile,
                                              const Eigen::Isometry3d& pose);

// A posed polyline of bones with one frame per bone (rotation whose z axis points along the bone).
struct BoneChain {
  std::vector<Eigen::Vector3d> points;     // n + 1 joint positions
  std::vector<Eigen::Quaterniond> frames;  // n bone frames
};

// Frames along a polyline: z along each segment, x the component of `side` normal to it (a
// segment parallel to `side` falls back to `fallback_side`), y = z x x.
[[nodiscard]] BoneChain ChainThrough(std::span<const Eigen::Vector3d> points,
                                     const Eigen::Vector3d& side,
                                     const Eigen::Vector3d& fallback_side);

// A bending tube along `chain`: ring s of the profile goes to the point at the same fraction of
// the chain's rest length `rest_lengths` (one per bone, metres; the posed bones may differ), with
// a frame blended smoothly from one bone to the next around each joint. Profile positions before
// 0 or past the rest length extend the first or last bone.
[[nodiscard]] std::vector<TubeRing> BentTube(std::span<const ProfileRing> profile,
                                             const BoneChain& chain,
                                             std::span<const double> rest_lengths);

// The rotation whose z axis is `direction` and whose x axis is the part of `side` normal to it
// (or of `fallback_side` when `side` is parallel to `direction`).
[[nodiscard]] Eigen::Matrix3d FrameAlong(const Eigen::Vector3d& direction,
                                         const Eigen::Vector3d& side,
                                         const Eigen::Vector3d& fallback_side);

// A flat rectangle (two triangles) with corners origin, origin + edge_u, origin + edge_u +
// edge_v, origin + edge_v, texture coordinates (0,0)..(repeat_u, repeat_v); it faces
// edge_u x edge_v.
[[nodiscard]] SurfaceMesh QuadMesh(const Eigen::Vector3d& origin, const Eigen::Vector3d& edge_u,
                                   const Eigen::Vector3d& edge_v, float repeat_u, float repeat_v,
                                   int texture);

// A box centred at `center` with half-extents `half` rotated by `yaw_rad` about z, each face
// textured once.
[[nodiscard]] SurfaceMesh BoxMesh(const Eigen::Vector3d& center, const Eigen::Vector3d& half,
                                  double yaw_rad, int texture);

// Appends `mesh`'s triangles to `into` (which must have no grid: the result is a plain mesh).
void AppendMesh(const SurfaceMesh& mesh, SurfaceMesh& into);

// Smooth noise in [0, 1] on a lattice of random values (seeded, reproducible), periodic in x with
// period `period_x` lattice cells (so textures wrap around tubes), smoothly interpolated.
class ValueNoise {
 public:
  ValueNoise(std::uint64_t seed, int period_x, int period_y);
  // One octave at lattice coordinates (x, y).
  [[nodiscard]] double At(double x, double y) const;
  // `octaves` octaves with halving amplitude and doubling frequency, normalised to [0, 1].
  [[nodiscard]] double Fbm(double x, double y, int octaves) const;

 private:
  int period_x_;
  int period_y_;
  std::vector<float> lattice_;
};

// Paints a width x height BGR texture from `albedo(u, v)` (RGB in [0, 1], evaluated at texel
// centres), in parallel; deterministic.
[[nodiscard]] cv::Mat PaintTexture(int width, int height,
                                   const std::function<Eigen::Vector3f(double, double)>& albedo);

}  // namespace swan::studio
