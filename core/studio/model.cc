// The model subject: an animated 3D model file (studio_model.h) posed per frame by its own
// animation, split into parts for ground truth, with surface coordinates and a procedural texture.
//
// Parts: a skinned mesh is split by the dominant bone of each triangle (the bone with the largest
// summed weight over its three vertices), so a character's parts are its limbs and segments, as
// for the procedural subjects; a rigid mesh is one part. Models with more parts than ground truth
// can hold (255) fall back to one part per mesh.
//
// Surface coordinates: the mesh's own UVs when they are usable for the part (a non-degenerate
// range, and no two (u, v) triangles covering the same place, which rules out mirrored or stacked
// UV islands), affinely mapped to [0, 1]^2 over the part's UV bounding box; otherwise a procedural
// parameterisation of the part's bind-pose shape about its principal axes: cylindrical (v along
// the longest axis, u the angle around it, vertices duplicated along the seam) or, for a flat
// part, planar. A fixed (part, u, v) is then the same material point in every frame, because the
// coordinates ride on the vertices that skinning moves.
//
// Studio frame: the file's up axis (y unless FBX metadata says otherwise) becomes +z and its
// front (+z of a y-up file) faces the audience (-y); the model is scaled so the largest side of
// its per-frame bounding box over the clip is model_size_m, centred over the origin in frame 0
// and stood on the ground (its lowest point over the clip at z = 0).
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <utility>

#include "core/studio/studio_model.h"
#include "core/studio/studio_resources.h"
#include "core/studio/studio_subjects.h"

namespace swan::studio::internal {
namespace {

// Horizontal travel over the clip above which the automatic camera tracks the model.
constexpr double kTrackingTravelM = 1.5;
// Ground truth holds part ids up to this (render/studio/studio_renderer.cc).
constexpr int kMaxParts = 255;
// Mesh UVs are used when at most this fraction of the covered UV cells is covered twice.
constexpr double kMaxUvOverlapFraction = 0.02;
// Side of the grid the UV overlap test rasterises on.
constexpr int kUvGridSide = 256;
// A part whose third principal extent is below this fraction of its second is flat.
constexpr double kFlatRatio = 0.08;

std::vector<Eigen::Vector3f> DefaultPalette() {
  return {{0.80F, 0.42F, 0.24F}, {0.20F, 0.55F, 0.58F}, {0.85F, 0.70F, 0.25F},
          {0.35F, 0.42F, 0.72F}, {0.50F, 0.62F, 0.25F}, {0.70F, 0.30F, 0.45F},
          {0.55F, 0.40F, 0.30F}, {0.30F, 0.65F, 0.45F}};
}

// What one part is made of: triangles of one mesh instance, with their own vertices.
struct PartGeometry {
  int mesh = 0;
  std::vector<std::uint32_t> source_vertex;  // part vertex -> mesh vertex
  std::vector<Eigen::Vector2f> uv;           // [0, 1]^2
  std::vector<std::uint32_t> indices;
  int texture = -1;
};

// Fraction of the covered cells of a kUvGridSide grid over the (u, v) box that more than one
// triangle covers (cell centres tested, so neighbours sharing an edge do not count).
double UvOverlapFraction(const std::vector<Eigen::Vector2d>& uv,
                         const std::vector<std::uint32_t>& indices, const Eigen::Vector2d& lo,
                         const Eigen::Vector2d& size) {
  std::vector<std::uint8_t> hits(static_cast<std::size_t>(kUvGridSide * kUvGridSide), 0);
  for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
    Eigen::Vector2d p[3];
    for (int k = 0; k < 3; ++k) {
      p[k] = (uv[indices[t + static_cast<std::size_t>(k)]] - lo).cwiseQuotient(size) * kUvGridSide;
    }
    const double det =
        (p[1] - p[0]).x() * (p[2] - p[0]).y() - (p[1] - p[0]).y() * (p[2] - p[0]).x();
    if (std::abs(det) < 1e-12) continue;
    const int x0 =
        std::max(0, static_cast<int>(std::floor(std::min({p[0].x(), p[1].x(), p[2].x()}))));
    const int x1 = std::min(kUvGridSide - 1,
                            static_cast<int>(std::ceil(std::max({p[0].x(), p[1].x(), p[2].x()}))));
    const int y0 =
        std::max(0, static_cast<int>(std::floor(std::min({p[0].y(), p[1].y(), p[2].y()}))));
    const int y1 = std::min(kUvGridSide - 1,
                            static_cast<int>(std::ceil(std::max({p[0].y(), p[1].y(), p[2].y()}))));
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const Eigen::Vector2d c(x + 0.5, y + 0.5);
        const Eigen::Vector2d d = c - p[0];
        const double b = (d.x() * (p[2] - p[0]).y() - d.y() * (p[2] - p[0]).x()) / det;
        const double g = ((p[1] - p[0]).x() * d.y() - (p[1] - p[0]).y() * d.x()) / det;
        if (b < 0.0 || g < 0.0 || b + g > 1.0) continue;
        auto& cell = hits[static_cast<std::size_t>(y * kUvGridSide + x)];
        cell = static_cast<std::uint8_t>(std::min(cell + 1, 2));
      }
    }
  }
  const auto covered = std::count_if(hits.begin(), hits.end(), [](auto h) { return h > 0; });
  const auto doubled = std::count(hits.begin(), hits.end(), 2);
  return covered > 0 ? static_cast<double>(doubled) / static_cast<double>(covered) : 1.0;
}

// Maps `uv` affinely onto [0, 1]^2 over its bounding box (a degenerate direction goes to 0.5).
void NormaliseUv(std::vector<Eigen::Vector2d>& uv) {
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  for (const auto& t : uv) {
    lo = lo.cwiseMin(t);
    hi = hi.cwiseMax(t);
  }
  for (auto& t : uv) {
    for (int k = 0; k < 2; ++k) t[k] = hi[k] > lo[k] ? (t[k] - lo[k]) / (hi[k] - lo[k]) : 0.5;
  }
}

// Builds the part's vertices and surface coordinates from the triangles `triangles` (indices of
// the mesh's first triangle vertex) of `mesh`.
PartGeometry BuildPart(const ModelMesh& mesh, int mesh_index,
                       const std::vector<std::size_t>& triangles) {
  PartGeometry part;
  part.mesh = mesh_index;
  std::map<std::uint32_t, std::uint32_t> local;
  for (const std::size_t t : triangles) {
    for (std::size_t k = 0; k < 3; ++k) {
      const std::uint32_t v = mesh.indices[t + k];
      auto [it, inserted] = local.emplace(v, static_cast<std::uint32_t>(part.source_vertex.size()));
      if (inserted) part.source_vertex.push_back(v);
      part.indices.push_back(it->second);
    }
  }
  // The mesh's UVs, when usable.
  std::vector<Eigen::Vector2d> uv;
  if (!mesh.uv.empty()) {
    for (const auto v : part.source_vertex) uv.push_back(mesh.uv[v].cast<double>());
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector2d hi = -lo;
    for (const auto& t : uv) {
      lo = lo.cwiseMin(t);
      hi = hi.cwiseMax(t);
    }
    const Eigen::Vector2d size = hi - lo;
    const bool usable = size.x() > 1e-6 && size.y() > 1e-6 &&
                        UvOverlapFraction(uv, part.indices, lo, size) <= kMaxUvOverlapFraction;
    if (!usable) uv.clear();
  }
  if (uv.empty()) {
    // Procedural: principal axes of the bind-pose shape.
    const std::size_t n = part.source_vertex.size();
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto v : part.source_vertex) mean += mesh.positions[v].cast<double>();
    mean /= static_cast<double>(n);
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
    for (const auto v : part.source_vertex) {
      const Eigen::Vector3d d = mesh.positions[v].cast<double>() - mean;
      covariance += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
    // Eigenvalues ascending: column 2 is the longest axis.
    const Eigen::Vector3d axis = solver.eigenvectors().col(2);
    const Eigen::Vector3d side = solver.eigenvectors().col(1);
    const Eigen::Vector3d thin = solver.eigenvectors().col(0);
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d hi = -lo;
    std::vector<Eigen::Vector3d> local_points;
    for (const auto v : part.source_vertex) {
      const Eigen::Vector3d d = mesh.positions[v].cast<double>() - mean;
      const Eigen::Vector3d q(d.dot(side), d.dot(thin), d.dot(axis));
      local_points.push_back(q);
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
    const Eigen::Vector3d extent = hi - lo;
    if (extent.y() < kFlatRatio * extent.x()) {
      for (const auto& q : local_points) uv.emplace_back(q.x(), q.z());
    } else {
      for (const auto& q : local_points) {
        uv.emplace_back(0.5 + std::atan2(q.y(), q.x()) / (2.0 * M_PI), q.z());
      }
      // Triangles across the seam (u jumps by more than half a turn) get copies of their
      // low-u vertices at u + 1, so no triangle spans the whole circumference.
      std::map<std::uint32_t, std::uint32_t> seam_copy;
      for (std::size_t t = 0; t + 2 < part.indices.size(); t += 3) {
        double u_min = 2.0;
        double u_max = -1.0;
        for (std::size_t k = 0; k < 3; ++k) {
          u_min = std::min(u_min, uv[part.indices[t + k]].x());
          u_max = std::max(u_max, uv[part.indices[t + k]].x());
        }
        if (u_max - u_min <= 0.5) continue;
        for (std::size_t k = 0; k < 3; ++k) {
          const std::uint32_t v = part.indices[t + k];
          if (uv[v].x() >= 0.5) continue;
          auto [it, inserted] = seam_copy.emplace(v, static_cast<std::uint32_t>(uv.size()));
          if (inserted) {
            uv.emplace_back(uv[v].x() + 1.0, uv[v].y());
            part.source_vertex.push_back(part.source_vertex[v]);
          }
          part.indices[t + k] = it->second;
        }
      }
    }
  }
  NormaliseUv(uv);
  part.uv.reserve(uv.size());
  for (const auto& t : uv) part.uv.push_back(t.cast<float>());
  return part;
}

// The rotation from the file's frame into the studio frame: the file's up axis (0 = x, 1 = y,
// 2 = z, with its sign) becomes +z. y-up files (glTF, BVH, most FBX and Collada after assimp's
// own conversion) face +z, which goes to -y (the audience); z-up files face -y already.
Eigen::Matrix3d StudioFromFile(int up_axis, int up_sign) {
  Eigen::Matrix3d m;  // rows: the studio axes in file coordinates
  if (up_axis == 2) {
    m.setIdentity();
  } else if (up_axis == 0) {
    m << 0, 1, 0, 0, 0, 1, 1, 0, 0;
  } else {
    m << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  }
  if (up_sign < 0) m = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal() * m;
  return m;
}

class ModelSubject final : public SubjectModel {
 public:
  static Expected<std::unique_ptr<ModelSubject>> Create(AnimatedModel model,
                                                        const Eigen::Matrix3d& orientation,
                                                        SubjectContext& context) {
    const StudioParams& params = context.params;
    if (params.model_animation >= static_cast<int>(model.animations.size())) {
      std::string names;
      for (const auto& a : model.animations) {
        names += (names.empty() ? "'" : ", '") + a.name + "'";
      }
      return MakeError(ErrorCode::kInvalidParams,
                       "video.model_animation = " + std::to_string(params.model_animation) +
                           ", but " + model.source + " has " +
                           std::to_string(model.animations.size()) + " animation(s) (" + names +
                           "); use 0 to " + std::to_string(model.animations.size() - 1));
    }
    auto subject = std::unique_ptr<ModelSubject>(new ModelSubject(std::move(model)));
    if (auto ok = subject->Prepare(orientation, context); !ok) return tl::unexpected(ok.error());
    return subject;
  }

  std::vector<SurfaceMesh> Pose(int frame) const override {
    const auto world = ModelNodeTransforms(model_, animation_, FrameTime(frame));
    std::vector<PosedModelMesh> posed(model_.meshes.size());
    std::vector<bool> needed(model_.meshes.size(), false);
    for (const auto& part : parts_) needed[static_cast<std::size_t>(part.mesh)] = true;
    for (std::size_t m = 0; m < model_.meshes.size(); ++m) {
      if (needed[m]) posed[m] = PoseModelMesh(model_.meshes[m], world);
    }
    std::vector<SurfaceMesh> meshes;
    meshes.reserve(parts_.size());
    for (std::size_t p = 0; p < parts_.size(); ++p) {
      const PartGeometry& part = parts_[p];
      const PosedModelMesh& source = posed[static_cast<std::size_t>(part.mesh)];
      SurfaceMesh mesh;
      mesh.part_id = Parts()[p].id;
      mesh.texture = part.texture;
      mesh.positions.reserve(part.source_vertex.size());
      mesh.normals.reserve(part.source_vertex.size());
      for (const auto v : part.source_vertex) {
        mesh.positions.push_back((linear_ * source.positions[v] + offset_).cast<float>());
        mesh.normals.push_back((rotation_ * source.normals[v]).cast<float>());
      }
      mesh.uv = part.uv;
      mesh.indices = part.indices;
      meshes.push_back(std::move(mesh));
    }
    return meshes;
  }

  CameraStyle Camera() const override {
    CameraStyle style;
    style.azimuth_deg = 0.0;
    style.elevation_deg = 10.0;
    style.fill = 0.75;
    style.min_eye_height_m = 0.3;
    style.tracking = travel_m_ > kTrackingTravelM;
    return style;
  }

  Habitat Home() const override { return Habitat::kLand; }

 private:
  explicit ModelSubject(AnimatedModel model) : model_(std::move(model)) {}

  double FrameTime(int frame) const { return speed_ * frame / fps_; }

  Expected<void> Prepare(const Eigen::Matrix3d& orientation, SubjectContext& context) {
    const StudioParams& params = context.params;
    animation_ = params.model_animation;
    fps_ = params.fps;
    speed_ = params.motion_speed;
    if (auto ok = SplitParts(); !ok) return ok;

    // Scale and placement from the posed bounds over the clip, in the studio orientation.
    std::vector<Eigen::AlignedBox3d> boxes(static_cast<std::size_t>(params.frames));
    for (int i = 0; i < params.frames; ++i) {
      const auto world = ModelNodeTransforms(model_, animation_, FrameTime(i));
      std::vector<bool> done(model_.meshes.size(), false);
      for (const auto& part : parts_) {
        const auto m = static_cast<std::size_t>(part.mesh);
        if (done[m]) continue;
        done[m] = true;
        const PosedModelMesh posed = PoseModelMesh(model_.meshes[m], world);
        for (const auto& p : posed.positions) {
          boxes[static_cast<std::size_t>(i)].extend(orientation * p);
        }
      }
    }
    double size = 0.0;
    double lowest = std::numeric_limits<double>::infinity();
    for (const auto& box : boxes) {
      size = std::max(size, box.sizes().maxCoeff());
      lowest = std::min(lowest, box.min().z());
    }
    if (!(size > 0.0) || !std::isfinite(size)) {
      return MakeError(ErrorCode::kInvalidParams,
                       "model file " + model_.source +
                           " is degenerate: its posed meshes have no extent to film");
    }
    const double scale = params.model_size_m / size;
    rotation_ = orientation;
    linear_ = scale * orientation;
    const Eigen::Vector3d center = boxes.front().center();
    offset_ = Eigen::Vector3d(-scale * center.x(), -scale * center.y(), -scale * lowest);
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector2d hi = -lo;
    for (const auto& box : boxes) {
      const Eigen::Vector2d c = scale * box.center().head<2>();
      lo = lo.cwiseMin(c);
      hi = hi.cwiseMax(c);
    }
    travel_m_ = (hi - lo).norm();
    PaintTextures(context);
    return {};
  }

  // Parts by dominant bone, or per mesh when that gives too many.
  Expected<void> SplitParts() {
    struct Group {
      int mesh;
      int bone;  // -1: the whole mesh (rigid, or triangles no bone holds)
      std::vector<std::size_t> triangles;
    };
    std::vector<Group> by_bone;
    std::vector<Group> by_mesh;
    for (std::size_t m = 0; m < model_.meshes.size(); ++m) {
      const ModelMesh& mesh = model_.meshes[m];
      Group whole{static_cast<int>(m), -1, {}};
      std::map<int, std::vector<std::size_t>> groups;
      for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        whole.triangles.push_back(t);
        int dominant = -1;
        if (mesh.Skinned()) {
          std::vector<double> sum(mesh.bones.size(), 0.0);
          for (std::size_t k = 0; k < 3; ++k) {
            const VertexWeights& w = mesh.weights[mesh.indices[t + k]];
            for (std::size_t s = 0; s < 4; ++s) {
              if (w.bone[s] >= 0) sum[static_cast<std::size_t>(w.bone[s])] += w.weight[s];
            }
          }
          const auto best = std::max_element(sum.begin(), sum.end());
          if (best != sum.end() && *best > 0.0) dominant = static_cast<int>(best - sum.begin());
        }
        groups[dominant].push_back(t);
      }
      for (auto& [bone, triangles] : groups) {
        by_bone.push_back(Group{static_cast<int>(m), bone, std::move(triangles)});
      }
      by_mesh.push_back(std::move(whole));
    }
    const bool per_bone = static_cast<int>(by_bone.size()) <= kMaxParts;
    std::vector<Group>& chosen = per_bone ? by_bone : by_mesh;
    if (static_cast<int>(chosen.size()) > kMaxParts) {
      return MakeError(ErrorCode::kInvalidParams,
                       "model file " + model_.source + " has " + std::to_string(chosen.size()) +
                           " meshes; the studio's ground truth holds at most " +
                           std::to_string(kMaxParts) + " parts: merge meshes before exporting");
    }
    int skinned_meshes = 0;
    for (const auto& mesh : model_.meshes) skinned_meshes += mesh.Skinned() ? 1 : 0;
    std::map<std::string, int> name_count;
    for (const auto& group : chosen) {
      const ModelMesh& mesh = model_.meshes[static_cast<std::size_t>(group.mesh)];
      std::string name = mesh.name;
      if (group.bone >= 0) {
        const std::string& bone = mesh.bones[static_cast<std::size_t>(group.bone)].name;
        name = skinned_meshes > 1 ? mesh.name + "/" + bone : bone;
      }
      if (name.empty()) name = "part";
      const int seen = name_count[name]++;
      if (seen > 0) name += "#" + std::to_string(seen + 1);
      AddPart(name);
      parts_.push_back(BuildPart(mesh, group.mesh, group.triangles));
    }
    return {};
  }

  void PaintTextures(SubjectContext& context) {
    const auto palette = DefaultPalette();
    const int side = parts_.size() > 32 ? 128 : 256;
    for (std::size_t p = 0; p < parts_.size(); ++p) {
      const Eigen::Vector3f main =
          context.colors.empty()
              ? palette[p % palette.size()]
              : context.colors.front() * static_cast<float>(0.9 + 0.2 * context.rng.Uniform01());
      const Eigen::Vector3f accent =
          PickColor(context.colors, 1, Mix(main, {0.95F, 0.93F, 0.88F}, 0.6));
      const ValueNoise noise(context.rng.NextU64(), 8, 8);
      const ValueNoise jitter(context.rng.NextU64(), 10, 10);
      parts_[p].texture = context.textures.Add(PaintTexture(side, side, [=](double u, double v) {
        // Mottled base with a lattice of jittered spots: features for optical flow everywhere.
        const Eigen::Vector3f base =
            main * static_cast<float>(0.7 + 0.5 * noise.Fbm(u * 8.0, v * 8.0, 4));
        const double cu = u * 10.0;
        const double cv = v * 10.0;
        const double du = cu - std::floor(cu) - 0.5 + 0.25 * (jitter.At(cu, cv) - 0.5);
        const double dv = cv - std::floor(cv) - 0.5 + 0.25 * (jitter.At(cv, cu) - 0.5);
        const double spot = 1.0 - Step(0.16, 0.24, std::hypot(du, dv));
        return Eigen::Vector3f(Mix(base, accent, 0.85 * spot));
      }));
    }
  }

  AnimatedModel model_;
  std::vector<PartGeometry> parts_;
  int animation_ = 0;
  double fps_ = 16.0;
  double speed_ = 1.0;
  Eigen::Matrix3d rotation_ = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d linear_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d offset_ = Eigen::Vector3d::Zero();
  double travel_m_ = 0.0;
};

}  // namespace

Expected<std::unique_ptr<SubjectModel>> MakeModel(SubjectContext& context) {
  const std::filesystem::path requested(context.params.model_file);
  std::filesystem::path path = requested;
  std::error_code ec;
  if (requested.is_relative() && !std::filesystem::exists(requested, ec)) {
    // A model shipped with the studio resources.
    auto found = FindStudioResource(std::filesystem::path("models") / requested);
    if (found) path = *found;
  }
  auto model = LoadAnimatedModel(path);
  if (!model) return tl::unexpected(model.error());
  auto subject = ModelSubject::Create(std::move(*model),
                                      StudioFromFile(model->up_axis, model->up_sign), context);
  if (!subject) return tl::unexpected(subject.error());
  return std::unique_ptr<SubjectModel>(std::move(*subject));
}

}  // namespace swan::studio::internal
