#include "core/studio/studio_model.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <cctype>
#include <cmath>
#include <map>
#include <string_view>
#include <type_traits>
#include <utility>

namespace swan::studio {
namespace fs = std::filesystem;

namespace {

// assimp's default when a file does not say how fast its ticks run.
constexpr double kDefaultTicksPerSecond = 25.0;

Eigen::Matrix4d ToEigen(const aiMatrix4x4& m) {
  Eigen::Matrix4d out;
  for (unsigned r = 0; r < 4; ++r) {
    for (unsigned c = 0; c < 4; ++c) out(r, c) = static_cast<double>(m[r][c]);
  }
  return out;
}

std::string Lower(std::string text) {
  for (auto& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

// Flattens the hierarchy depth first, so parents precede children.
void Flatten(const aiNode* node, int parent, std::vector<ModelNode>& nodes,
             std::vector<const aiNode*>& sources) {
  const int index = static_cast<int>(nodes.size());
  nodes.push_back(ModelNode{node->mName.C_Str(), parent, ToEigen(node->mTransformation)});
  sources.push_back(node);
  for (unsigned i = 0; i < node->mNumChildren; ++i) {
    Flatten(node->mChildren[i], index, nodes, sources);
  }
}

bool Finite(const aiVector3D& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// Index of the last key time <= t, for interpolating between it and the next one.
template <typename T>
T Interpolate(const std::vector<double>& times, const std::vector<T>& values, double t,
              const T& fallback) {
  if (values.empty()) return fallback;
  if (values.size() == 1 || t <= times.front()) return values.front();
  if (t >= times.back()) return values.back();
  const auto upper = std::upper_bound(times.begin(), times.end(), t);
  const std::size_t k = static_cast<std::size_t>(upper - times.begin()) - 1;
  const double span = times[k + 1] - times[k];
  const double s = span > 0.0 ? (t - times[k]) / span : 0.0;
  if constexpr (std::is_same_v<T, Eigen::Quaterniond>) {
    return values[k].slerp(s, values[k + 1]).normalized();
  } else {
    return values[k] + s * (values[k + 1] - values[k]);
  }
}

}  // namespace

Expected<AnimatedModel> LoadAnimatedModel(const fs::path& path) {
  const std::string file = path.string();
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    return MakeError(ErrorCode::kNotFound,
                     "model file " + file +
                         " does not exist (video.model_file: give a path "
                         "relative to the project folder, or an absolute one)");
  }
  Assimp::Importer importer;
  const std::string extension = Lower(path.extension().string());
  if (extension.empty() || !importer.IsExtensionSupported(extension)) {
    std::string supported;
    importer.GetExtensionList(supported);
    return MakeError(ErrorCode::kInvalidParams,
                     "model file " + file + ": assimp does not import '" + extension +
                         "' files; use glTF/GLB, FBX, Collada (.dae) or BVH (assimp reads " +
                         supported + ")");
  }
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE,
                              aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  importer.SetPropertyInteger(AI_CONFIG_PP_LBW_MAX_WEIGHTS, 4);
  const unsigned flags = aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                         aiProcess_LimitBoneWeights | aiProcess_GenSmoothNormals |
                         aiProcess_SortByPType | aiProcess_ValidateDataStructure;
  const aiScene* scene = importer.ReadFile(file, flags);
  if (scene == nullptr || scene->mRootNode == nullptr) {
    const std::string what = importer.GetErrorString();
    return MakeError(ErrorCode::kCorruptData, "model file " + file +
                                                  " cannot be read: assimp says: " +
                                                  (what.empty() ? std::string("no scene") : what));
  }

  AnimatedModel model;
  model.source = path.filename().string();
  if (scene->mMetaData != nullptr) {
    std::int32_t axis = 1;
    std::int32_t sign = 1;
    if (scene->mMetaData->Get("UpAxis", axis) && axis >= 0 && axis <= 2) model.up_axis = axis;
    if (scene->mMetaData->Get("UpAxisSign", sign)) model.up_sign = sign < 0 ? -1 : 1;
  }
  std::vector<const aiNode*> sources;
  Flatten(scene->mRootNode, -1, model.nodes, sources);
  std::map<std::string, int, std::less<>> node_by_name;
  for (std::size_t n = 0; n < model.nodes.size(); ++n) {
    node_by_name.emplace(model.nodes[n].name, static_cast<int>(n));
  }

  const bool incomplete = (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) != 0;
  for (std::size_t n = 0; n < sources.size() && !incomplete; ++n) {
    const aiNode* node = sources[n];
    for (unsigned k = 0; k < node->mNumMeshes; ++k) {
      const unsigned mesh_index = node->mMeshes[k];
      if (mesh_index >= scene->mNumMeshes) continue;
      const aiMesh* source = scene->mMeshes[mesh_index];
      if ((source->mPrimitiveTypes & aiPrimitiveType_TRIANGLE) == 0 || source->mNumFaces == 0) {
        continue;
      }
      ModelMesh mesh;
      mesh.name = source->mName.length > 0 ? std::string(source->mName.C_Str())
                                           : "mesh" + std::to_string(mesh_index);
      mesh.node = static_cast<int>(n);
      const unsigned vertices = source->mNumVertices;
      mesh.positions.reserve(vertices);
      mesh.normals.reserve(vertices);
      for (unsigned v = 0; v < vertices; ++v) {
        const aiVector3D& p = source->mVertices[v];
        if (!Finite(p)) {
          return MakeError(ErrorCode::kCorruptData, "model file " + file + ": mesh '" + mesh.name +
                                                        "' has a vertex with a "
                                                        "non-finite coordinate");
        }
        mesh.positions.emplace_back(p.x, p.y, p.z);
        Eigen::Vector3f normal = Eigen::Vector3f::UnitZ();
        if (source->mNormals != nullptr && Finite(source->mNormals[v])) {
          const aiVector3D& q = source->mNormals[v];
          const Eigen::Vector3f candidate(q.x, q.y, q.z);
          if (candidate.norm() > 1e-12F) normal = candidate.normalized();
        }
        mesh.normals.push_back(normal);
      }
      if (source->HasTextureCoords(0)) {
        mesh.uv.reserve(vertices);
        for (unsigned v = 0; v < vertices; ++v) {
          const aiVector3D& t = source->mTextureCoords[0][v];
          mesh.uv.emplace_back(std::isfinite(t.x) ? t.x : 0.0F, std::isfinite(t.y) ? t.y : 0.0F);
        }
      }
      for (unsigned f = 0; f < source->mNumFaces; ++f) {
        const aiFace& face = source->mFaces[f];
        if (face.mNumIndices != 3) continue;
        for (unsigned i = 0; i < 3; ++i) mesh.indices.push_back(face.mIndices[i]);
      }
      if (mesh.indices.empty()) continue;
      if (source->mNumBones > 0) {
        mesh.weights.assign(vertices, VertexWeights{});
        for (unsigned b = 0; b < source->mNumBones; ++b) {
          const aiBone* bone = source->mBones[b];
          const auto found = node_by_name.find(std::string_view(bone->mName.C_Str()));
          if (found == node_by_name.end()) {
            return MakeError(ErrorCode::kCorruptData, "model file " + file + ": mesh '" +
                                                          mesh.name +
                                                          "' is skinned to a "
                                                          "bone '" +
                                                          std::string(bone->mName.C_Str()) +
                                                          "' that is not a node of the hierarchy");
          }
          const int bone_index = static_cast<int>(mesh.bones.size());
          mesh.bones.push_back(
              ModelBone{bone->mName.C_Str(), found->second, ToEigen(bone->mOffsetMatrix)});
          for (unsigned w = 0; w < bone->mNumWeights; ++w) {
            const aiVertexWeight& weight = bone->mWeights[w];
            if (weight.mVertexId >= vertices || !(weight.mWeight > 0.0F)) continue;
            VertexWeights& slots = mesh.weights[weight.mVertexId];
            // Keep the four largest (LimitBoneWeights already did; this guards the rest).
            auto smallest = std::min_element(slots.weight.begin(), slots.weight.end());
            if (*smallest < weight.mWeight) {
              const auto slot = static_cast<std::size_t>(smallest - slots.weight.begin());
              slots.weight[slot] = weight.mWeight;
              slots.bone[slot] = bone_index;
            }
          }
        }
        for (auto& slots : mesh.weights) {
          float sum = 0.0F;
          for (const float w : slots.weight) sum += w;
          if (sum <= 0.0F) continue;
          for (auto& w : slots.weight) w /= sum;
        }
      }
      model.meshes.push_back(std::move(mesh));
    }
  }
  if (model.meshes.empty()) {
    return MakeError(ErrorCode::kInvalidParams,
                     "model file " + file + " has no triangle meshes to film (assimp found " +
                         std::to_string(scene->mNumMeshes) +
                         " meshes, none with triangles); export the model with its geometry");
  }

  for (unsigned a = 0; a < scene->mNumAnimations; ++a) {
    const aiAnimation* source = scene->mAnimations[a];
    const double ticks_per_second =
        source->mTicksPerSecond > 0.0 ? source->mTicksPerSecond : kDefaultTicksPerSecond;
    ModelAnimation animation;
    animation.name = source->mName.C_Str();
    animation.duration_s = source->mDuration / ticks_per_second;
    for (unsigned c = 0; c < source->mNumChannels; ++c) {
      const aiNodeAnim* track = source->mChannels[c];
      const auto found = node_by_name.find(std::string_view(track->mNodeName.C_Str()));
      if (found == node_by_name.end()) continue;  // animates nothing we draw
      ModelChannel channel;
      channel.node = found->second;
      for (unsigned k = 0; k < track->mNumPositionKeys; ++k) {
        const auto& key = track->mPositionKeys[k];
        channel.position_times_s.push_back(key.mTime / ticks_per_second);
        channel.positions.emplace_back(key.mValue.x, key.mValue.y, key.mValue.z);
      }
      for (unsigned k = 0; k < track->mNumRotationKeys; ++k) {
        const auto& key = track->mRotationKeys[k];
        channel.rotation_times_s.push_back(key.mTime / ticks_per_second);
        Eigen::Quaterniond q(key.mValue.w, key.mValue.x, key.mValue.y, key.mValue.z);
        if (q.norm() < 1e-12) q = Eigen::Quaterniond::Identity();
        // Keep consecutive keys in one hemisphere so slerp takes the short way.
        if (!channel.rotations.empty() && channel.rotations.back().dot(q) < 0.0) {
          q.coeffs() = -q.coeffs();
        }
        channel.rotations.push_back(q.normalized());
      }
      for (unsigned k = 0; k < track->mNumScalingKeys; ++k) {
        const auto& key = track->mScalingKeys[k];
        channel.scaling_times_s.push_back(key.mTime / ticks_per_second);
        channel.scalings.emplace_back(key.mValue.x, key.mValue.y, key.mValue.z);
      }
      animation.channels.push_back(std::move(channel));
    }
    if (animation.duration_s > 0.0 && std::isfinite(animation.duration_s) &&
        !animation.channels.empty()) {
      model.animations.push_back(std::move(animation));
    }
  }
  if (model.animations.empty()) {
    return MakeError(ErrorCode::kInvalidParams,
                     "model file " + file + " has no animation (" +
                         std::to_string(scene->mNumAnimations) +
                         " found, none that moves a node over a positive duration); the studio "
                         "films moving models: export the file with its animation");
  }
  return model;
}

std::vector<Eigen::Matrix4d> ModelNodeTransforms(const AnimatedModel& model, int animation,
                                                 double time_s) {
  const ModelAnimation& clip = model.animations[static_cast<std::size_t>(animation)];
  const double t = time_s - clip.duration_s * std::floor(time_s / clip.duration_s);
  std::vector<Eigen::Matrix4d> local(model.nodes.size());
  for (std::size_t n = 0; n < model.nodes.size(); ++n) local[n] = model.nodes[n].local;
  for (const auto& channel : clip.channels) {
    const Eigen::Matrix4d& rest = model.nodes[static_cast<std::size_t>(channel.node)].local;
    // Tracks a channel lacks keep the file transform's own component.
    const Eigen::Affine3d rest_affine(rest);
    Eigen::Matrix3d rest_rotation;
    Eigen::Matrix3d rest_scaling;
    rest_affine.computeRotationScaling(&rest_rotation, &rest_scaling);
    const Eigen::Vector3d position = Interpolate(channel.position_times_s, channel.positions, t,
                                                 Eigen::Vector3d(rest.block<3, 1>(0, 3)));
    const Eigen::Quaterniond rotation = Interpolate(channel.rotation_times_s, channel.rotations, t,
                                                    Eigen::Quaterniond(rest_rotation));
    const Eigen::Vector3d scaling = Interpolate(channel.scaling_times_s, channel.scalings, t,
                                                Eigen::Vector3d(rest_scaling.diagonal()));
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m.block<3, 3>(0, 0) = rotation.toRotationMatrix() * scaling.asDiagonal();
    m.block<3, 1>(0, 3) = position;
    local[static_cast<std::size_t>(channel.node)] = m;
  }
  std::vector<Eigen::Matrix4d> world(model.nodes.size());
  for (std::size_t n = 0; n < model.nodes.size(); ++n) {
    const int parent = model.nodes[n].parent;
    world[n] = parent < 0 ? local[n] : world[static_cast<std::size_t>(parent)] * local[n];
  }
  return world;
}

PosedModelMesh PoseModelMesh(const ModelMesh& mesh,
                             const std::vector<Eigen::Matrix4d>& node_world) {
  PosedModelMesh posed;
  const std::size_t n = mesh.positions.size();
  posed.positions.resize(n);
  posed.normals.resize(n);
  const Eigen::Matrix4d& rigid = node_world[static_cast<std::size_t>(mesh.node)];
  std::vector<Eigen::Matrix4d> skin(mesh.bones.size());
  for (std::size_t b = 0; b < mesh.bones.size(); ++b) {
    skin[b] = node_world[static_cast<std::size_t>(mesh.bones[b].node)] * mesh.bones[b].offset;
  }
  for (std::size_t v = 0; v < n; ++v) {
    Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
    bool weighted = false;
    if (mesh.Skinned()) {
      const VertexWeights& slots = mesh.weights[v];
      for (std::size_t k = 0; k < 4; ++k) {
        if (slots.bone[k] < 0 || slots.weight[k] <= 0.0F) continue;
        m += static_cast<double>(slots.weight[k]) * skin[static_cast<std::size_t>(slots.bone[k])];
        weighted = true;
      }
    }
    // A rigid mesh, or a skinned vertex no bone holds: the instancing node places it.
    if (!weighted) m = rigid;
    const Eigen::Vector3d p = mesh.positions[v].cast<double>();
    posed.positions[v] = m.block<3, 3>(0, 0) * p + m.block<3, 1>(0, 3);
    const Eigen::Vector3d normal = m.block<3, 3>(0, 0) * mesh.normals[v].cast<double>();
    const double length = normal.norm();
    posed.normals[v] = length > 1e-12 ? Eigen::Vector3d(normal / length) : Eigen::Vector3d::UnitZ();
  }
  return posed;
}

}  // namespace swan::studio
