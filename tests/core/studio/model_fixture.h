// A small animated, skinned glTF 2.0 model written by code, for the studio's model subject tests:
// a capped tube ("worm") 2 units long along +y (glTF is y-up), radius 0.25, on two bones. The
// root bone sits at the origin, the tip bone at (0, 1, 0) as its child; a vertex at height y has
// weight 1 - s on the root bone and s on the tip bone, s = clamp((y - 0.5) / 1.0, 0, 1). The one
// animation turns the tip bone about z through the key frames of kWormKeys (linear, in seconds
// and degrees), so the upper half bends left and right and back.
//
// The options leave pieces out so the same writer makes the broken inputs: no animation, no mesh.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "core/common/atomic_file.h"

namespace swan::testing {

struct WormKey {
  double time_s;
  double angle_deg;  // tip bone about +z
};
inline constexpr WormKey kWormKeys[] = {
    {0.0, 0.0}, {0.5, 50.0}, {1.0, 0.0}, {1.5, -50.0}, {2.0, 0.0}};
inline constexpr double kWormRadius = 0.25;
inline constexpr double kWormLength = 2.0;
inline constexpr int kWormRings = 17;
inline constexpr int kWormSegments = 16;

struct WormOptions {
  bool animation = true;
  bool mesh = true;
  bool uv = true;  // write TEXCOORD_0 (a cylindrical unwrap with its own seam vertices)
};

// Weight of the tip bone at height y.
inline double WormTipWeight(double y) { return std::clamp((y - 0.5) / 1.0, 0.0, 1.0); }

inline std::string Base64(const std::vector<std::uint8_t>& bytes) {
  static constexpr char kTable[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::uint32_t a = bytes[i];
    const std::uint32_t b = i + 1 < bytes.size() ? bytes[i + 1] : 0;
    const std::uint32_t c = i + 2 < bytes.size() ? bytes[i + 2] : 0;
    const std::uint32_t triple = (a << 16) | (b << 8) | c;
    out += kTable[(triple >> 18) & 63];
    out += kTable[(triple >> 12) & 63];
    out += i + 1 < bytes.size() ? kTable[(triple >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? kTable[triple & 63] : '=';
  }
  return out;
}

// Writes the worm as a .gltf file with an embedded buffer.
inline bool WriteWormGltf(const std::filesystem::path& path, const WormOptions& options = {}) {
  std::vector<float> positions;
  std::vector<float> uvs;
  std::vector<std::uint16_t> joints;
  std::vector<float> weights;
  std::vector<std::uint16_t> indices;
  // Rings from y = 0 to y = kWormLength with rounded ends (radius shrinking to 0 at the poles);
  // kWormSegments + 1 columns, the last repeating the first at u = 1.
  for (int k = 0; k < kWormRings; ++k) {
    const double t = static_cast<double>(k) / (kWormRings - 1);
    const double y = kWormLength * t;
    const double end = std::min(t, 1.0 - t) / 0.12;
    const double r = kWormRadius * (end >= 1.0 ? 1.0 : std::sqrt(std::max(0.0, end * (2.0 - end))));
    for (int j = 0; j <= kWormSegments; ++j) {
      const double u = static_cast<double>(j) / kWormSegments;
      const double angle = 2.0 * M_PI * u;
      positions.insert(positions.end(),
                       {static_cast<float>(r * std::sin(angle)), static_cast<float>(y),
                        static_cast<float>(r * std::cos(angle))});
      uvs.insert(uvs.end(), {static_cast<float>(u), static_cast<float>(t)});
      const double s = WormTipWeight(y);
      joints.insert(joints.end(), {0, 1, 0, 0});
      weights.insert(weights.end(),
                     {static_cast<float>(1.0 - s), static_cast<float>(s), 0.0F, 0.0F});
    }
  }
  const int columns = kWormSegments + 1;
  for (int k = 0; k + 1 < kWormRings; ++k) {
    for (int j = 0; j < kWormSegments; ++j) {
      const auto a = static_cast<std::uint16_t>(k * columns + j);
      const auto b = static_cast<std::uint16_t>(k * columns + j + 1);
      const auto c = static_cast<std::uint16_t>((k + 1) * columns + j + 1);
      const auto d = static_cast<std::uint16_t>((k + 1) * columns + j);
      // Counter-clockwise seen from outside (+z at u = 0 faces the viewer).
      indices.insert(indices.end(), {a, b, c, a, c, d});
    }
  }
  const std::vector<float> inverse_bind = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0,  0, 1,
                                           1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -1, 0, 1};
  std::vector<float> times;
  std::vector<float> rotations;
  for (const auto& key : kWormKeys) {
    times.push_back(static_cast<float>(key.time_s));
    const double half = 0.5 * key.angle_deg * M_PI / 180.0;
    rotations.insert(rotations.end(), {0.0F, 0.0F, static_cast<float>(std::sin(half)),
                                       static_cast<float>(std::cos(half))});
  }

  std::vector<std::uint8_t> buffer;
  nlohmann::json views = nlohmann::json::array();
  nlohmann::json accessors = nlohmann::json::array();
  auto add = [&](const void* data, std::size_t bytes, int component, std::size_t count,
                 const char* type, nlohmann::json extra = nlohmann::json::object()) {
    while (buffer.size() % 4 != 0) buffer.push_back(0);
    const std::size_t offset = buffer.size();
    const auto* p = static_cast<const std::uint8_t*>(data);
    buffer.insert(buffer.end(), p, p + bytes);
    views.push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", bytes}});
    nlohmann::json accessor = {{"bufferView", views.size() - 1},
                               {"componentType", component},
                               {"count", count},
                               {"type", type}};
    accessor.update(extra);
    accessors.push_back(accessor);
    return static_cast<int>(accessors.size()) - 1;
  };
  const std::size_t vertex_count = positions.size() / 3;
  const int index_accessor =
      add(indices.data(), indices.size() * 2, 5123, indices.size(), "SCALAR");
  const int position_accessor =
      add(positions.data(), positions.size() * 4, 5126, vertex_count, "VEC3",
          {{"min", {-kWormRadius, 0.0, -kWormRadius}},
           {"max", {kWormRadius, kWormLength, kWormRadius}}});
  const int uv_accessor = add(uvs.data(), uvs.size() * 4, 5126, vertex_count, "VEC2");
  const int joint_accessor = add(joints.data(), joints.size() * 2, 5123, vertex_count, "VEC4");
  const int weight_accessor = add(weights.data(), weights.size() * 4, 5126, vertex_count, "VEC4");
  const int bind_accessor = add(inverse_bind.data(), inverse_bind.size() * 4, 5126, 2, "MAT4");
  const int time_accessor = add(times.data(), times.size() * 4, 5126, times.size(), "SCALAR",
                                {{"min", {times.front()}}, {"max", {times.back()}}});
  const int rotation_accessor =
      add(rotations.data(), rotations.size() * 4, 5126, times.size(), "VEC4");

  nlohmann::json attributes = {{"POSITION", position_accessor},
                               {"JOINTS_0", joint_accessor},
                               {"WEIGHTS_0", weight_accessor}};
  if (options.uv) attributes["TEXCOORD_0"] = uv_accessor;
  nlohmann::json body = {{"name", "worm"}};
  if (options.mesh) {
    body["mesh"] = 0;
    body["skin"] = 0;
  }
  nlohmann::json gltf = {
      {"asset", {{"version", "2.0"}, {"generator", "swan tests/core/studio/model_fixture.h"}}},
      {"scene", 0},
      {"scenes", {{{"nodes", {0, 1}}}}},
      {"nodes",
       {body,
        {{"name", "root_bone"}, {"children", {2}}},
        {{"name", "tip_bone"}, {"translation", {0.0, 1.0, 0.0}}}}},
      {"buffers",
       {{{"byteLength", buffer.size()},
         {"uri", "data:application/octet-stream;base64," + Base64(buffer)}}}},
      {"bufferViews", views},
      {"accessors", accessors}};
  if (options.mesh) {
    gltf["meshes"] = {
        {{"name", "worm"},
         {"primitives", {{{"attributes", attributes}, {"indices", index_accessor}, {"mode", 4}}}}}};
    gltf["skins"] = {{{"joints", {1, 2}}, {"inverseBindMatrices", bind_accessor}}};
  }
  if (options.animation) {
    gltf["animations"] = {
        {{"name", "wiggle"},
         {"channels", {{{"sampler", 0}, {"target", {{"node", 2}, {"path", "rotation"}}}}}},
         {"samplers",
          {{{"input", time_accessor},
            {"output", rotation_accessor},
            {"interpolation", "LINEAR"}}}}}};
  }
  return WriteFileAtomic(path, std::string_view(gltf.dump(1))).has_value();
}

// Where the worm's rest point `rest` (file units) is at `time_s`, by the fixture's own kinematics
// (independent of the loader): the tip bone's rotation interpolated between keys (angles linearly,
// which for rotations about one axis is what slerp gives), then linear blend skinning.
inline Eigen::Vector3d WormPointAt(const Eigen::Vector3d& rest, double time_s) {
  const double duration = kWormKeys[std::size(kWormKeys) - 1].time_s;
  const double t = std::fmod(time_s, duration);
  double angle_deg = 0.0;
  for (std::size_t k = 0; k + 1 < std::size(kWormKeys); ++k) {
    if (t >= kWormKeys[k].time_s && t <= kWormKeys[k + 1].time_s) {
      const double s = (t - kWormKeys[k].time_s) / (kWormKeys[k + 1].time_s - kWormKeys[k].time_s);
      angle_deg =
          kWormKeys[k].angle_deg + s * (kWormKeys[k + 1].angle_deg - kWormKeys[k].angle_deg);
      break;
    }
  }
  const Eigen::Vector3d joint(0.0, 1.0, 0.0);
  const Eigen::Vector3d bent =
      Eigen::AngleAxisd(angle_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()) * (rest - joint) +
      joint;
  const double s = WormTipWeight(rest.y());
  return (1.0 - s) * rest + s * bent;
}

}  // namespace swan::testing
