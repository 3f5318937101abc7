#include "core/studio/studio_scene.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cassert>
#include <cctype>
#include <cmath>
#include <limits>
#include <map>
#include <utility>

#include "core/common/rng.h"
#include "core/studio/studio_subjects.h"

namespace swan::studio {

namespace internal {

struct StudioSceneData {
  StudioParams params;
  std::unique_ptr<SubjectModel> subject;
  std::vector<SurfaceTexture> textures;
  StudioSet set;
  std::vector<StudioCamera> cameras;
  bool contact_shadows = false;
  bool foam = false;
  int shadow_texture = -1;
  int foam_texture = -1;
};

}  // namespace internal

namespace {

struct NamedColor {
  const char* name;
  Eigen::Vector3f rgb;
};

const std::vector<NamedColor>& Palette() {
  static const std::vector<NamedColor> palette = {
      {"red", {0.75F, 0.12F, 0.10F}},     {"orange", {0.90F, 0.45F, 0.10F}},
      {"yellow", {0.92F, 0.80F, 0.15F}},  {"green", {0.15F, 0.55F, 0.20F}},
      {"blue", {0.12F, 0.25F, 0.75F}},    {"purple", {0.45F, 0.18F, 0.60F}},
      {"pink", {0.92F, 0.50F, 0.65F}},    {"brown", {0.45F, 0.28F, 0.15F}},
      {"black", {0.06F, 0.06F, 0.07F}},   {"white", {0.92F, 0.92F, 0.90F}},
      {"grey", {0.50F, 0.50F, 0.50F}},    {"gray", {0.50F, 0.50F, 0.50F}},
      {"gold", {0.85F, 0.65F, 0.20F}},    {"silver", {0.75F, 0.76F, 0.78F}},
      {"beige", {0.85F, 0.75F, 0.60F}},   {"navy", {0.08F, 0.10F, 0.35F}},
      {"teal", {0.10F, 0.50F, 0.50F}},    {"cyan", {0.20F, 0.75F, 0.85F}},
      {"magenta", {0.80F, 0.15F, 0.60F}}, {"maroon", {0.45F, 0.08F, 0.10F}},
      {"olive", {0.45F, 0.45F, 0.15F}},   {"tan", {0.75F, 0.60F, 0.42F}},
      {"cream", {0.95F, 0.90F, 0.78F}},   {"chestnut", {0.50F, 0.22F, 0.10F}},
  };
  return palette;
}

std::vector<std::pair<StudioSubject, std::string>> SubjectChoices() {
  return {{StudioSubject::kHumanoid, "humanoid"},
          {StudioSubject::kHorse, "horse"},
          {StudioSubject::kWhale, "whale"},
          {StudioSubject::kBird, "bird"},
          {StudioSubject::kModel, "model"}};
}

struct ClipDefinition {
  const char* name;
  StudioSubject subject;
  const char* mocap_file;
  double mocap_start_s;
  const char* prompt;  // what the clip shows, as a show prompt
};

// The clips' motion windows were chosen by looking at the files: 01_01 ("forward jumps, turn
// around") jumps forward from 1.5 s on; Boxing_Toes circles and punches from 3 s on.
constexpr ClipDefinition kClips[] = {
    {"horse-gallop", StudioSubject::kHorse, "", 0.0, "A horse galloping across a meadow."},
    {"whale-breach", StudioSubject::kWhale, "", 0.0,
     "A humpback whale breaching out of calm water, rolling, and falling back."},
    {"dancer", StudioSubject::kHumanoid, "01_01.bvh", 1.5,
     "A dancer leaping forward and turning around."},
    {"boxer", StudioSubject::kHumanoid, "Boxing_Toes.bvh", 3.0,
     "A boxer circling on his toes and throwing punches."},
    {"bird-flap", StudioSubject::kBird, "", 0.0, "A bird flapping its wings in flight."},
};
constexpr std::string_view kClutteredSuffix = "-cluttered";

// The distance from `target` along -forward at which every corner of `box` fits inside
// `fill` of the picture (tan_half_v, tan_half_h: tangents of the half field of view).
double FitDistance(const Eigen::AlignedBox3d& box, const Eigen::Vector3d& target,
                   const Eigen::Vector3d& forward, const Eigen::Vector3d& right,
                   const Eigen::Vector3d& up, double tan_half_v, double tan_half_h, double fill) {
  double distance = 0.0;
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3d p =
        box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(corner)) - target;
    const double depth = p.dot(forward);
    distance = std::max(distance, std::abs(p.dot(right)) / (tan_half_h * fill) - depth);
    distance = std::max(distance, std::abs(p.dot(up)) / (tan_half_v * fill) - depth);
  }
  return distance;
}

std::vector<StudioCamera> FrameCameras(const StudioParams& params,
                                       const std::vector<Eigen::AlignedBox3d>& boxes,
                                       const internal::CameraStyle& style, bool tracking) {
  const int n = static_cast<int>(boxes.size());
  StudioCamera base;
  const double az = style.azimuth_deg * M_PI / 180.0;
  const double el = style.elevation_deg * M_PI / 180.0;
  const Eigen::Vector3d forward(std::sin(az) * std::cos(el), std::cos(az) * std::cos(el),
                                -std::sin(el));
  const Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d up = right.cross(forward);
  const double tan_half_v = std::tan(0.5 * base.vertical_fov_deg * M_PI / 180.0);
  const double tan_half_h = tan_half_v * params.width_px / params.height_px;

  std::vector<Eigen::Vector3d> targets(static_cast<std::size_t>(n));
  double distance = 0.5;
  if (!tracking) {
    Eigen::AlignedBox3d all;
    for (const auto& box : boxes) all.extend(box);
    const Eigen::Vector3d center = all.center();
    std::fill(targets.begin(), targets.end(), center);
    distance = std::max(
        distance, FitDistance(all, center, forward, right, up, tan_half_v, tan_half_h, style.fill));
  } else {
    // Follow the box centres smoothed by a Gaussian of 0.4 s, so the camera glides rather than
    // jitters with the subject's stride; it follows horizontally only, at the height of the
    // clip's overall centre, so jumps and bounces show as motion in the picture.
    Eigen::AlignedBox3d all;
    for (const auto& box : boxes) all.extend(box);
    const double sigma = std::max(1.0, 0.4 * params.fps);
    const int radius = static_cast<int>(std::ceil(3.0 * sigma));
    for (int i = 0; i < n; ++i) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      double weight = 0.0;
      for (int k = -radius; k <= radius; ++k) {
        const int j = std::clamp(i + k, 0, n - 1);
        const double w = std::exp(-0.5 * k * k / (sigma * sigma));
        sum += w * boxes[static_cast<std::size_t>(j)].center();
        weight += w;
      }
      targets[static_cast<std::size_t>(i)] = sum / weight;
      targets[static_cast<std::size_t>(i)].z() = all.center().z();
    }
    for (int i = 0; i < n; ++i) {
      distance = std::max(distance, FitDistance(boxes[static_cast<std::size_t>(i)],
                                                targets[static_cast<std::size_t>(i)], forward,
                                                right, up, tan_half_v, tan_half_h, style.fill));
    }
  }
  std::vector<StudioCamera> cameras(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    StudioCamera& camera = cameras[static_cast<std::size_t>(i)];
    camera.target = targets[static_cast<std::size_t>(i)];
    camera.eye = camera.target - distance * forward;
    // Keep the eye above the ground or the water: raise it and look at the same target.
    camera.eye.z() = std::max(camera.eye.z(), style.min_eye_height_m);
    camera.up = Eigen::Vector3d::UnitZ();
    camera.near_m = std::max(0.05, 0.05 * distance);
    camera.far_m = 6000.0;
  }
  return cameras;
}

// A horizontal decal square centred at (x, y), `radius_x` by `radius_y`, just above z = 0.
SurfaceMesh GroundDecal(double x, double y, double radius_x, double radius_y, double height,
                        int texture, float opacity) {
  SurfaceMesh decal = QuadMesh({x - radius_x, y - radius_y, height}, {2.0 * radius_x, 0.0, 0.0},
                               {0.0, 2.0 * radius_y, 0.0}, 1.0F, 1.0F, texture);
  decal.decal = true;
  decal.opacity = opacity;
  return decal;
}

// Soft shadows under the parts near the ground, as if lit by an overcast sky: one blob per part,
// the size of the part's footprint, fading with its height above the ground.
void AddContactShadows(const std::vector<SurfaceMesh>& subject, int texture,
                       std::vector<SurfaceMesh>& effects) {
  constexpr double kFadeHeightM = 0.8;  // darkness falls by 1/e per this height
  constexpr double kMaxDarkness = 0.45;
  constexpr double kMaxHeightM = 1.5;
  for (const auto& mesh : subject) {
    Eigen::AlignedBox3d box;
    for (const auto& p : mesh.positions) box.extend(p.cast<double>());
    if (box.isEmpty() || box.min().z() > kMaxHeightM) continue;
    const double height = std::max(0.0, box.min().z());
    const Eigen::Vector3d center = box.center();
    const Eigen::Vector3d half = 0.5 * box.sizes();
    effects.push_back(
        GroundDecal(center.x(), center.y(), 1.3 * half.x() + 0.06, 1.3 * half.y() + 0.06, 0.004,
                    texture, static_cast<float>(kMaxDarkness * std::exp(-height / kFadeHeightM))));
  }
}

// Foam where the subject pierces the water surface z = 0: one patch per 0.8 m cell of the
// waterline.
void AddFoam(const std::vector<SurfaceMesh>& subject, int texture,
             std::vector<SurfaceMesh>& effects) {
  constexpr double kCellM = 0.8;
  std::map<std::pair<long, long>, std::pair<Eigen::Vector2d, int>> cells;
  for (const auto& mesh : subject) {
    for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
      for (int e = 0; e < 3; ++e) {
        const Eigen::Vector3d a = mesh.positions[mesh.indices[t + e]].cast<double>();
        const Eigen::Vector3d b = mesh.positions[mesh.indices[t + (e + 1) % 3]].cast<double>();
        if ((a.z() >= 0.0) == (b.z() >= 0.0)) continue;
        const Eigen::Vector3d p = a + (a.z() / (a.z() - b.z())) * (b - a);
        const auto key = std::make_pair(static_cast<long>(std::floor(p.x() / kCellM)),
                                        static_cast<long>(std::floor(p.y() / kCellM)));
        // Eigen vectors are not zeroed by value-initialisation: start each cell explicitly.
        auto& cell = cells.try_emplace(key, Eigen::Vector2d::Zero(), 0).first->second;
        cell.first += p.head<2>();
        cell.second += 1;
      }
    }
  }
  for (const auto& [key, cell] : cells) {
    const Eigen::Vector2d p = cell.first / cell.second;
    const double r =
        0.55 * kCellM + 0.08 * static_cast<double>((key.first * 7 + key.second * 3) % 5);
    effects.push_back(GroundDecal(p.x(), p.y(), r, r, 0.01, texture, 0.7F));
  }
}

}  // namespace

namespace internal {

Eigen::AlignedBox3d SubjectModel::FramingBox(int frame) const {
  Eigen::AlignedBox3d box;
  for (const auto& mesh : Pose(frame)) {
    for (const auto& p : mesh.positions) box.extend(p.cast<double>());
  }
  return box;
}

double Step(double edge0, double edge1, double x) {
  const double t = std::clamp((x - edge0) / (edge1 - edge0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

Eigen::Vector3f PickColor(const std::vector<Eigen::Vector3f>& colors, std::size_t index,
                          const Eigen::Vector3f& fallback) {
  return index < colors.size() ? colors[index] : fallback;
}

int TextureSide(double metres) {
  // About 400 texels per metre.
  const double texels = metres * 400.0;
  int side = 32;
  while (side < 1024 && side < texels) side *= 2;
  return side;
}

}  // namespace internal

std::string_view StudioSubjectName(StudioSubject subject) {
  switch (subject) {
    case StudioSubject::kHumanoid:
      return "humanoid";
    case StudioSubject::kHorse:
      return "horse";
    case StudioSubject::kWhale:
      return "whale";
    case StudioSubject::kBird:
      return "bird";
    case StudioSubject::kModel:
      return "model";
  }
  return "humanoid";
}

Expected<StudioSubject> ParseStudioSubject(std::string_view name) {
  for (const auto& [subject, text] : SubjectChoices()) {
    if (text == name) return subject;
  }
  return MakeError(ErrorCode::kInvalidArgument,
                   "unknown studio subject '" + std::string(name) +
                       "'; valid subjects: humanoid, horse, whale, bird, model");
}

std::vector<std::string> StudioColorNames() {
  std::vector<std::string> names;
  for (const auto& color : Palette()) names.emplace_back(color.name);
  return names;
}

Expected<std::vector<Eigen::Vector3f>> ParseStudioColors(std::string_view colors) {
  std::vector<Eigen::Vector3f> out;
  std::string modifier;
  std::string word;
  auto finish_word = [&]() -> Expected<void> {
    if (word.empty()) return {};
    std::string lower = word;
    for (auto& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    word.clear();
    if (lower == "and" || lower == "with") return {};
    if (lower == "light" || lower == "dark" || lower == "pale" || lower == "bright") {
      modifier = lower;
      return {};
    }
    for (const auto& named : Palette()) {
      if (lower != named.name) continue;
      Eigen::Vector3f rgb = named.rgb;
      if (modifier == "light") rgb = internal::Mix(rgb, Eigen::Vector3f::Ones(), 0.4);
      if (modifier == "pale") rgb = internal::Mix(rgb, Eigen::Vector3f::Ones(), 0.6);
      if (modifier == "dark") rgb *= 0.5F;
      if (modifier == "bright") {
        const float mean = rgb.mean();
        rgb = (mean + 1.25F * (rgb.array() - mean)).matrix().cwiseMax(0.0F).cwiseMin(1.0F);
      }
      modifier.clear();
      out.push_back(rgb);
      return {};
    }
    std::string names;
    for (const auto& named : Palette())
      names += (names.empty() ? "" : ", ") + std::string(named.name);
    return MakeError(ErrorCode::kInvalidParams,
                     "video.colors: unknown colour word '" + lower + "' in '" +
                         std::string(colors) + "'; use colour names (" + names +
                         "), optionally after light, dark, pale or bright");
  };
  for (const char c : colors) {
    if (std::isalpha(static_cast<unsigned char>(c))) {
      word.push_back(c);
    } else if (c == ',' || c == '&' || c == '-' || c == '/' ||
               std::isspace(static_cast<unsigned char>(c))) {
      if (auto ok = finish_word(); !ok) return tl::unexpected(ok.error());
    } else {
      return MakeError(ErrorCode::kInvalidParams,
                       "video.colors: unexpected character '" + std::string(1, c) + "' in '" +
                           std::string(colors) + "'; write colour words such as 'red and white'");
    }
  }
  if (auto ok = finish_word(); !ok) return tl::unexpected(ok.error());
  if (!modifier.empty()) {
    return MakeError(ErrorCode::kInvalidParams, "video.colors: '" + modifier +
                                                    "' must be followed by a colour name in '" +
                                                    std::string(colors) + "'");
  }
  return out;
}

Expected<void> StudioParams::Validate() const {
  if (auto parsed = ParseStudioColors(colors); !parsed) return tl::unexpected(parsed.error());
  if (subject == StudioSubject::kHumanoid && mocap_file.empty()) {
    return MakeError(ErrorCode::kInvalidParams,
                     "video.mocap_file: a humanoid needs a BVH motion-capture file (e.g. "
                     "01_01.bvh or Boxing_Toes.bvh, or a path to your own)");
  }
  if (subject == StudioSubject::kModel && model_file.empty()) {
    return MakeError(ErrorCode::kInvalidParams,
                     "video.model_file: the model subject needs an animated 3D model file "
                     "(glTF/GLB, FBX, Collada .dae, BVH, ...); set video.model_file to its path");
  }
  if (width_px <= 0 || height_px <= 0) {
    return MakeError(ErrorCode::kInvalidParams,
                     "video.width_px and video.height_px must be positive, got " +
                         std::to_string(width_px) + "x" + std::to_string(height_px) +
                         "; give a size such as 1280x720");
  }
  if (width_px % 2 != 0 || height_px % 2 != 0) {
    return MakeError(ErrorCode::kInvalidParams,
                     "video.width_px and video.height_px must be even (video encoders need it), "
                     "got " +
                         std::to_string(width_px) + "x" + std::to_string(height_px));
  }
  if (!(fps > 0.0) || !std::isfinite(fps) || !(motion_speed > 0.0)) {
    return MakeError(ErrorCode::kInvalidParams, "video.fps and video.motion_speed must be > 0");
  }
  return {};
}

const ParamTable<StudioParams>& StudioParamTable() {
  static const auto table =
      ParamTable<StudioParams>("video")
          .Enum("subject", &StudioParams::subject, SubjectChoices(),
                "What the studio films: a mocap humanoid, a galloping horse, a breaching whale, "
                "a flapping bird, or an animated 3D model file (model_file)")
          .String("mocap_file", &StudioParams::mocap_file,
                  "Humanoid motion: a BVH file in the studio's mocap folder (01_01.bvh, "
                  "Boxing_Toes.bvh) or a path")
          .Double("mocap_start_s", &StudioParams::mocap_start_s, "s", 0.0, 3600.0,
                  "Where in the motion-capture file the clip starts")
          .String("model_file", &StudioParams::model_file,
                  "Model subject: an animated 3D model file (glTF/GLB, FBX, Collada, BVH), "
                  "relative to the project folder or absolute")
          .Int("model_animation", &StudioParams::model_animation, "", 0, 1000,
               "Model subject: which of the file's animations plays (0: the first)")
          .Double("model_size_m", &StudioParams::model_size_m, "m", 0.01, 1000.0,
                  "Model subject: the largest side of its bounding box after scaling")
          .Double("motion_speed", &StudioParams::motion_speed, "", 0.1, 10.0,
                  "Playback speed of the motion relative to real time")
          .Int("width_px", &StudioParams::width_px, "px", 16, 7680, "Frame width (even)")
          .Int("height_px", &StudioParams::height_px, "px", 16, 4320, "Frame height (even)")
          .Int("frames", &StudioParams::frames, "frames", 1, 10000,
               "Number of frames (Wan 2.2 makes 81)")
          .Double("fps", &StudioParams::fps, "frames/s", 1.0, 240.0, "Frame rate")
          .Enum("background", &StudioParams::background,
                std::vector<std::pair<StudioBackground, std::string>>{
                    {StudioBackground::kPlain, "plain"},
                    {StudioBackground::kGradient, "gradient"},
                    {StudioBackground::kCluttered, "cluttered"}},
                "Behind the subject: one flat colour, a sky gradient, or a textured cluttered set")
          .Enum("camera", &StudioParams::camera,
                std::vector<std::pair<StudioCameraMode, std::string>>{
                    {StudioCameraMode::kAuto, "auto"},
                    {StudioCameraMode::kStatic, "static"},
                    {StudioCameraMode::kTracking, "tracking"}},
                "Camera: the subject's natural choice (auto), fixed, or following the subject")
          .String("colors", &StudioParams::colors,
                  "Subject colours, main first (e.g. 'red and white'); empty: the subject's own")
          .Int("seed", &StudioParams::seed, "", std::int64_t{0}, kMaxSeed,
               "Seed of the textures and the set's layout")
          .Int("supersample", &StudioParams::supersample, "", 1, 4,
               "Colour samples per pixel along each axis (anti-aliasing)")
          .Bool("surface_maps", &StudioParams::surface_maps,
                "Also write per-pixel surface-coordinate ground truth (part id, u, v)");
  return table;
}

std::vector<std::string> StudioClipNames() {
  std::vector<std::string> names;
  for (const auto& clip : kClips) names.emplace_back(clip.name);
  for (const auto& clip : kClips)
    names.push_back(std::string(clip.name) + std::string(kClutteredSuffix));
  return names;
}

namespace {

// The clip named `name` (with or without the cluttered suffix), or kInvalidArgument quoting the
// name and listing the valid ones.
Expected<std::pair<const ClipDefinition*, bool>> FindClip(std::string_view name) {
  std::string_view base = name;
  bool cluttered = false;
  if (base.size() > kClutteredSuffix.size() && base.ends_with(kClutteredSuffix)) {
    base.remove_suffix(kClutteredSuffix.size());
    cluttered = true;
  }
  for (const auto& clip : kClips) {
    if (base == clip.name) return std::pair{&clip, cluttered};
  }
  std::string names;
  for (const auto& n : StudioClipNames()) names += (names.empty() ? "" : ", ") + n;
  return MakeError(ErrorCode::kInvalidArgument,
                   "unknown studio clip '" + std::string(name) + "'; valid clips: " + names);
}

}  // namespace

Expected<StudioParams> StudioClipParams(std::string_view name) {
  auto found = FindClip(name);
  if (!found) return tl::unexpected(found.error());
  const auto [clip, cluttered] = *found;
  StudioParams params;
  params.subject = clip->subject;
  params.mocap_file = clip->mocap_file[0] != '\0' ? clip->mocap_file : params.mocap_file;
  params.mocap_start_s = clip->mocap_start_s;
  params.background = cluttered ? StudioBackground::kCluttered : StudioBackground::kGradient;
  return params;
}

Expected<std::string> StudioClipPrompt(std::string_view name) {
  auto found = FindClip(name);
  if (!found) return tl::unexpected(found.error());
  return std::string(found->first->prompt);
}

const StudioParams& StudioScene::Params() const { return data_->params; }
const std::vector<StudioPart>& StudioScene::Parts() const { return data_->subject->Parts(); }
const std::vector<SurfaceTexture>& StudioScene::Textures() const { return data_->textures; }
const std::vector<SurfaceMesh>& StudioScene::SetMeshes() const { return data_->set.meshes; }
const StudioLighting& StudioScene::Lighting() const { return data_->set.lighting; }
const Eigen::Vector3f& StudioScene::ClearColor() const { return data_->set.clear_color; }

const StudioCamera& StudioScene::Camera(int frame) const {
  assert(frame >= 0 && frame < FrameCount());
  return data_->cameras[static_cast<std::size_t>(frame)];
}

PosedFrame StudioScene::Frame(int frame) const {
  assert(frame >= 0 && frame < FrameCount());
  PosedFrame posed;
  posed.index = frame;
  posed.time_s = frame / Fps();
  posed.camera = Camera(frame);
  posed.subject = data_->subject->Pose(frame);
  if (data_->contact_shadows)
    AddContactShadows(posed.subject, data_->shadow_texture, posed.effects);
  if (data_->foam) AddFoam(posed.subject, data_->foam_texture, posed.effects);
  return posed;
}

std::optional<Eigen::Vector3f> StudioScene::SurfacePoint(int frame, int part,
                                                         const Eigen::Vector2f& uv) const {
  if (part < 1 || part > static_cast<int>(Parts().size())) return std::nullopt;
  const auto meshes = data_->subject->Pose(frame);
  return LocateOnSurface(meshes[static_cast<std::size_t>(part - 1)], uv);
}

std::optional<Eigen::Vector3f> LocateSurfacePoint(const PosedFrame& frame, int part,
                                                  const Eigen::Vector2f& uv) {
  for (const auto& mesh : frame.subject) {
    if (mesh.part_id == part) return LocateOnSurface(mesh, uv);
  }
  return std::nullopt;
}

Expected<StudioScene> BuildStudioScene(const StudioParams& params, const Progress& progress) {
  if (auto ok = params.Validate(); !ok) return tl::unexpected(ok.error());
  // Range checks the table holds, for callers that build params in code.
  if (auto json = StudioParamTable().FromJson(StudioParamTable().ToJson(params)); !json) {
    return tl::unexpected(json.error());
  }
  auto data = std::make_shared<internal::StudioSceneData>();
  data->params = params;
  auto colors = ParseStudioColors(params.colors);
  if (!colors) return tl::unexpected(colors.error());
  const Rng root(static_cast<std::uint64_t>(params.seed));
  internal::SubjectContext context{data->params, *colors, internal::TextureSink(data->textures),
                                   root.Stream(1)};
  switch (params.subject) {
    case StudioSubject::kHumanoid: {
      auto model = internal::MakeHumanoid(context);
      if (!model) return tl::unexpected(model.error());
      data->subject = std::move(*model);
      break;
    }
    case StudioSubject::kHorse:
      data->subject = internal::MakeHorse(context);
      break;
    case StudioSubject::kWhale:
      data->subject = internal::MakeWhale(context);
      break;
    case StudioSubject::kBird:
      data->subject = internal::MakeBird(context);
      break;
    case StudioSubject::kModel: {
      auto model = internal::MakeModel(context);
      if (!model) return tl::unexpected(model.error());
      data->subject = std::move(*model);
      break;
    }
  }
  progress.Report(0.3, "posing the subject");
  if (progress.IsCancelled()) return MakeError(ErrorCode::kCancelled, "studio scene cancelled");

  std::vector<Eigen::AlignedBox3d> boxes(static_cast<std::size_t>(params.frames));
  const internal::SubjectModel& subject = *data->subject;
  tbb::parallel_for(0, params.frames,
                    [&](int i) { boxes[static_cast<std::size_t>(i)] = subject.FramingBox(i); });
  if (progress.IsCancelled()) return MakeError(ErrorCode::kCancelled, "studio scene cancelled");
  const internal::CameraStyle style = subject.Camera();
  const bool tracking = params.camera == StudioCameraMode::kTracking ||
                        (params.camera == StudioCameraMode::kAuto && style.tracking);
  data->cameras = FrameCameras(params, boxes, style, tracking);

  Eigen::AlignedBox3d extent;
  for (const auto& box : boxes) extent.extend(box);
  Rng set_rng = root.Stream(2);
  internal::TextureSink set_textures(data->textures);
  data->set = internal::BuildSet(params.background, subject.Home(), extent, set_textures, set_rng);
  // Shadows need a ground to fall on (the plain background has none); foam needs water.
  data->contact_shadows =
      subject.Home() != internal::Habitat::kSea && params.background != StudioBackground::kPlain;
  data->foam = subject.Home() == internal::Habitat::kSea;
  data->shadow_texture = set_textures.Add(cv::Mat(1, 1, CV_8UC3, cv::Scalar(40, 38, 36)));
  const ValueNoise foam_noise(set_rng.NextU64(), 8, 8);
  data->foam_texture = set_textures.Add(PaintTexture(64, 64, [&](double u, double v) {
    const double n = foam_noise.Fbm(u * 8.0, v * 8.0, 3);
    return Eigen::Vector3f(Eigen::Vector3f::Constant(static_cast<float>(0.75 + 0.25 * n)));
  }));
  progress.Report(1.0, "studio scene ready");
  return StudioScene(std::move(data));
}

}  // namespace swan::studio
