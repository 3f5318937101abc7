// Internal to core/studio: the interface between the scene builder and the subject and set
// models. Not part of the public API.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <vector>

#include "core/common/error.h"
#include "core/common/rng.h"
#include "core/studio/studio_geometry.h"
#include "core/studio/studio_scene.h"

namespace swan::studio::internal {

// Where the subject lives, which decides the set around it.
enum class Habitat { kLand, kSea, kAir };

// How the scene builder frames a subject (see FrameCameras in studio_scene.cc).
struct CameraStyle {
  double azimuth_deg = 0.0;    // 0: from -y looking along +y; positive: from -x, looking to +x
  double elevation_deg = 8.0;  // positive: looking down onto the subject
  double fill = 0.8;           // fraction of the image height/width the subject may fill
  double min_eye_height_m = 0.3;
  bool tracking = false;  // the subject's choice for StudioCameraMode::kAuto
};

// Textures a model bakes go into the scene's list; meshes refer to them by index.
class TextureSink {
 public:
  explicit TextureSink(std::vector<SurfaceTexture>& textures) : textures_(textures) {}
  int Add(cv::Mat bgr) {
    textures_.push_back(SurfaceTexture{std::move(bgr)});
    return static_cast<int>(textures_.size()) - 1;
  }

 private:
  std::vector<SurfaceTexture>& textures_;
};

class SubjectModel {
 public:
  virtual ~SubjectModel() = default;
  // Parts with ids 1..N; Pose returns one mesh per part in this order.
  [[nodiscard]] const std::vector<StudioPart>& Parts() const { return parts_; }
  [[nodiscard]] virtual std::vector<SurfaceMesh> Pose(int frame) const = 0;
  // What the camera keeps in view at frame i: by default the bounding box of Pose(i).
  [[nodiscard]] virtual Eigen::AlignedBox3d FramingBox(int frame) const;
  [[nodiscard]] virtual CameraStyle Camera() const = 0;
  [[nodiscard]] virtual Habitat Home() const = 0;

 protected:
  int AddPart(std::string name) {
    const int id = static_cast<int>(parts_.size()) + 1;
    parts_.push_back(StudioPart{id, std::move(name)});
    return id;
  }

 private:
  std::vector<StudioPart> parts_;
};

// Everything a model factory gets: the params, the parsed colours (possibly empty), a place for
// textures and a random stream of its own.
struct SubjectContext {
  const StudioParams& params;
  std::vector<Eigen::Vector3f> colors;
  TextureSink textures;
  Rng rng;
};

Expected<std::unique_ptr<SubjectModel>> MakeHumanoid(SubjectContext& context);
std::unique_ptr<SubjectModel> MakeHorse(SubjectContext& context);
std::unique_ptr<SubjectModel> MakeWhale(SubjectContext& context);
std::unique_ptr<SubjectModel> MakeBird(SubjectContext& context);
Expected<std::unique_ptr<SubjectModel>> MakeModel(SubjectContext& context);

// The static set around a subject whose motion stays inside `extent` (union of its framing boxes
// over the clip).
struct StudioSet {
  std::vector<SurfaceMesh> meshes;
  Eigen::Vector3f clear_color = Eigen::Vector3f(0.7F, 0.72F, 0.75F);
  StudioLighting lighting;
};
StudioSet BuildSet(StudioBackground background, Habitat habitat, const Eigen::AlignedBox3d& extent,
                   TextureSink& textures, Rng& rng);

// Texture helpers shared by the models.
// Mixes a and b: (1 - t) a + t b.
inline Eigen::Vector3f Mix(const Eigen::Vector3f& a, const Eigen::Vector3f& b, double t) {
  return a + static_cast<float>(t) * (b - a);
}
// Smooth 0..1 step between edge0 and edge1.
double Step(double edge0, double edge1, double x);
// The colour `index` of `colors`, or `fallback` when there are fewer.
Eigen::Vector3f PickColor(const std::vector<Eigen::Vector3f>& colors, std::size_t index,
                          const Eigen::Vector3f& fallback);
// A texture side for a surface `metres` long at the studio's texel density, a power of two
// in [32, 1024].
int TextureSide(double metres);

}  // namespace swan::studio::internal
