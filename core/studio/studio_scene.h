// The studio: scene descriptions for the embedded, offline `video` backend (DESIGN.md section 1),
// and the posed scene of every frame that a renderer rasterises.
//
// A StudioParams (the `video` stage's parameters) names a subject, its motion, the picture size
// and frame rate, the background, the camera and the colours. BuildStudioScene turns it into a
// StudioScene: the subject's articulated body of smooth parts (each with a part id and surface
// coordinates (u, v) for ground truth, and a procedural albedo texture), the set around it, the
// lighting, and one camera per frame. StudioScene::Frame(i) poses everything for frame i as
// world-space triangle meshes; a renderer only has to draw them (render/studio/studio_renderer.h).
//
// Subjects:
//   humanoid  a body around a BVH skeleton (torso, neck, head with hair and face, shoulders,
//             upper arms, forearms, hands, thighs, shins, feet), clothed in a shirt (first
//             colour), trousers (second colour) and shoes, animated by motion capture.
//   horse     a galloping quadruped (transverse gallop, legs crossing and occluding each other)
//             running along +x at 6 m/s; the default camera tracks it.
//   whale     a humpback breaching: it rises through the water surface (z = 0), so the visible
//             area grows from zero, rolls about its long axis, and falls back.
//   bird      a gull circling and banking, flapping thin wings at 3.5 Hz; the default camera
//             follows it.
//   model     any animated 3D model file assimp reads (glTF/GLB, FBX, Collada, BVH, ...; see
//             studio_model.h): its meshes skinned by its first (or chosen) animation, one part
//             per dominant bone (per mesh for rigid meshes), scaled to model_size_m and stood on
//             the ground, with a procedural texture.
// Cameras (StudioCameraMode::kAuto): the horse and the bird are tracked, as is a humanoid whose
// motion travels more than 1.5 m (01_01's forward jumps); the whale and the boxer are filmed
// from one fixed camera framing the whole clip.
//
// Time: frame i shows time i / fps seconds after the clip start. World frame and units as in
// studio_geometry.h. Everything is deterministic: the same params give bit-identical meshes and
// textures (randomness comes from `seed` through core/common/rng.h).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/common/error.h"
#include "core/common/params.h"
#include "core/common/progress.h"
#include "core/studio/studio_geometry.h"

namespace swan::studio {

enum class StudioSubject { kHumanoid, kHorse, kWhale, kBird, kModel };
enum class StudioBackground {
  kPlain,      // one flat colour behind the subject (and flat water for the whale)
  kGradient,   // a sky gradient over a plain ground or sea
  kCluttered,  // a textured set: patterned ground, walls, props; clouds and rocks at sea
};
enum class StudioCameraMode {
  kAuto,      // the subject's natural choice: tracking for the horse, static otherwise
  kStatic,    // one fixed camera framing the subject over the whole clip
  kTracking,  // follows the subject (smoothed), keeping it framed
};

// "humanoid", "horse", "whale", "bird", "model"; and the reverse (kInvalidArgument listing the
// names).
[[nodiscard]] std::string_view StudioSubjectName(StudioSubject subject);
[[nodiscard]] Expected<StudioSubject> ParseStudioSubject(std::string_view name);

// Parameters of the studio video backend (parameter group "video").
struct StudioParams {
  StudioSubject subject = StudioSubject::kWhale;
  // humanoid only: a BVH file, either a name under the studio resources' mocap/ folder
  // ("01_01.bvh", see studio_resources.h) or a path to any BVH file.
  std::string mocap_file = "01_01.bvh";
  // humanoid only: where in the motion-capture file the clip starts (seconds).
  double mocap_start_s = 0.0;
  // model only: the animated model file, absolute or relative. The video stage resolves a
  // relative path against the project folder; BuildStudioScene takes it relative to the working
  // directory, then as a name under the studio resources' models/ folder.
  std::string model_file;
  // model only: which of the file's animations plays (0 = the first); it loops.
  int model_animation = 0;
  // model only: the size the model is scaled to: the largest side of its bounding box over the
  // clip (metres).
  double model_size_m = 1.8;
  // Playback speed of the motion relative to real time (mocap and procedural motions alike).
  double motion_speed = 1.0;
  int width_px = 1280;
  int height_px = 720;
  int frames = 81;  // Wan 2.2 produces 81 frames at 16 fps
  double fps = 16.0;
  StudioBackground background = StudioBackground::kGradient;
  StudioCameraMode camera = StudioCameraMode::kAuto;
  // Colour words for the subject, first = main colour, second = accent ("red and white",
  // "light blue, black"); empty keeps the subject's own colours. Words: the names listed by
  // StudioColorNames(), optionally after "light", "dark", "pale" or "bright"; "and", "with" and
  // commas are ignored. humanoid: shirt, trousers; horse: coat, mane and tail; whale: back,
  // flippers and belly; bird: body and wings, wing tips.
  std::string colors;
  std::int64_t seed = 1;
  // Colour is rendered at supersample x supersample samples per pixel and averaged (anti-aliased
  // edges); ground truth is sampled once at each pixel centre.
  int supersample = 2;
  // Whether RenderStudioClip also produces the per-pixel surface-coordinate maps.
  bool surface_maps = true;

  // Cross-field checks: colour words are known, the mocap file name is not empty for a humanoid
  // nor the model file for a model, width and height are positive and even (video encoders need
  // it). kInvalidParams naming the field.
  [[nodiscard]] Expected<void> Validate() const;
};

[[nodiscard]] const ParamTable<StudioParams>& StudioParamTable();

// Named clips used by later evaluations: horse-gallop, whale-breach, dancer (humanoid, 01_01.bvh),
// boxer (humanoid, Boxing_Toes.bvh), bird-flap, and each of them with the suffix "-cluttered"
// (the same clip over the cluttered set).
[[nodiscard]] std::vector<std::string> StudioClipNames();
// The parameters of a named clip (defaults for everything it does not set). kInvalidArgument
// quoting the name and listing the valid names for an unknown one.
[[nodiscard]] Expected<StudioParams> StudioClipParams(std::string_view name);
// A show prompt describing what the named clip shows (same errors as StudioClipParams).
[[nodiscard]] Expected<std::string> StudioClipPrompt(std::string_view name);

// The colour names `colors` accepts.
[[nodiscard]] std::vector<std::string> StudioColorNames();
// Parses `colors` into linear RGB albedos in [0, 1], in order. kInvalidParams naming the unknown
// word and the valid names.
[[nodiscard]] Expected<std::vector<Eigen::Vector3f>> ParseStudioColors(std::string_view colors);

// A part of the subject: the id written into ground truth, and a readable name ("left_forearm").
struct StudioPart {
  int id = 0;
  std::string name;
};

// Soft diffuse lighting: a key light plus a hemisphere of sky and ground light, no cast shadows
// (only the soft contact decals of PosedFrame::effects).
// Radiance = albedo * (key_rgb * max(0, wrap(n . key_direction)) + mix(ground_rgb, sky_rgb,
// (n.z + 1) / 2)), where wrap(x) = (x + key_wrap) / (1 + key_wrap), in linear RGB; albedo
// textures are sRGB-encoded.
struct StudioLighting {
  Eigen::Vector3f key_direction = Eigen::Vector3f(-0.35F, -0.55F, 0.76F);  // unit, towards light
  Eigen::Vector3f key_rgb = Eigen::Vector3f(0.62F, 0.60F, 0.56F);
  float key_wrap = 0.35F;
  Eigen::Vector3f sky_rgb = Eigen::Vector3f(0.50F, 0.53F, 0.58F);
  Eigen::Vector3f ground_rgb = Eigen::Vector3f(0.34F, 0.32F, 0.30F);
};

// Everything a renderer draws for one frame.
struct PosedFrame {
  int index = 0;
  double time_s = 0.0;
  StudioCamera camera;
  std::vector<SurfaceMesh> subject;  // one mesh per subject part, part ids >= 1, grid meshes
  // Decals that follow the subject (part id kSetPartId): soft contact shadows on the ground,
  // foam where the whale crosses the water. Drawn after everything else, never in ground truth.
  std::vector<SurfaceMesh> effects;
};

// The world position of material point (part, u, v) in a posed frame (see
// StudioScene::SurfacePoint); nullopt for a part id the frame does not have.
[[nodiscard]] std::optional<Eigen::Vector3f> LocateSurfacePoint(const PosedFrame& frame, int part,
                                                                const Eigen::Vector2f& uv);

namespace internal {
struct StudioSceneData;
}

// A prepared studio scene: immutable and cheap to copy (shared state); Frame() may be called from
// several threads at once.
class StudioScene {
 public:
  [[nodiscard]] const StudioParams& Params() const;
  [[nodiscard]] int Width() const { return Params().width_px; }
  [[nodiscard]] int Height() const { return Params().height_px; }
  [[nodiscard]] int FrameCount() const { return Params().frames; }
  [[nodiscard]] double Fps() const { return Params().fps; }

  // The subject's parts, ids 1..N in order.
  [[nodiscard]] const std::vector<StudioPart>& Parts() const;
  // Albedo textures referenced by SurfaceMesh::texture (subject and set).
  [[nodiscard]] const std::vector<SurfaceTexture>& Textures() const;
  // The static set (ground, sky, props, water), part id kSetPartId; the same for every frame.
  [[nodiscard]] const std::vector<SurfaceMesh>& SetMeshes() const;
  [[nodiscard]] const StudioLighting& Lighting() const;
  // Linear RGB of pixels no mesh covers.
  [[nodiscard]] const Eigen::Vector3f& ClearColor() const;
  // The camera of frame i (0 <= i < FrameCount()).
  [[nodiscard]] const StudioCamera& Camera(int frame) const;

  // Poses the subject for frame i (0 <= i < FrameCount()).
  [[nodiscard]] PosedFrame Frame(int frame) const;

  // The world position of material point (part, u, v) in frame i, exactly where the renderer
  // draws it (LocateOnSurface); nullopt for an unknown part. Occlusion is not considered. This
  // poses the frame on every call; for many points, pose once with Frame() and use
  // LocateSurfacePoint.
  [[nodiscard]] std::optional<Eigen::Vector3f> SurfacePoint(int frame, int part,
                                                            const Eigen::Vector2f& uv) const;

 private:
  friend Expected<StudioScene> BuildStudioScene(const StudioParams&, const Progress&);
  explicit StudioScene(std::shared_ptr<const internal::StudioSceneData> data)
      : data_(std::move(data)) {}
  std::shared_ptr<const internal::StudioSceneData> data_;
};

// Builds the scene: validates `params` (kInvalidParams), loads the motion-capture file for a
// humanoid (kNotFound naming the file and the folders searched; kCorruptData with file and line
// for a malformed one; kInvalidArgument when its skeleton lacks a joint the body needs) or the
// model file for a model (the errors of LoadAnimatedModel in studio_model.h), bakes the
// textures and frames the camera (which poses every frame once). kCancelled if `progress` is
// cancelled.
[[nodiscard]] Expected<StudioScene> BuildStudioScene(const StudioParams& params,
                                                     const Progress& progress = {});

}  // namespace swan::studio
