// Biovision Hierarchy (BVH) motion capture: parsing, forward kinematics and resampling.
//
// Format: a HIERARCHY section (one ROOT, nested JOINTs and End Sites, each with an OFFSET and, for
// ROOT and JOINT, a CHANNELS list in any order and any subset of Xposition Yposition Zposition
// Xrotation Yrotation Zrotation) followed by a MOTION section ("Frames: n", "Frame Time: s", then
// n lines of channel values in hierarchy order). Keywords are case-sensitive, as in every BVH
// writer; numbers may use any C locale floating-point spelling (".0083333", "-0.00000", "1e-3").
//
// Frames and units: everything here is in the file's own coordinate frame and length unit (most
// files are y-up; CMU files use roughly 1/17 m per unit, others centimetres). Angles in the file
// are degrees; the API uses radians only inside quaternions.
//
// Kinematics: joint j's local transform is T(offset_j + p_j) * R_j, where p_j holds its position
// channels (zero when it has none) and R_j is the product of one elementary rotation per rotation
// channel, multiplied in the order the channels are listed (CHANNELS 3 Zrotation Xrotation
// Yrotation gives R = Rz * Rx * Ry), each a right-handed rotation about the joint's local axis.
// The world transform is parent_world * local. End sites are joints without channels.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/common/error.h"

namespace swan::studio {

enum class BvhChannel { kXposition, kYposition, kZposition, kXrotation, kYrotation, kZrotation };

struct BvhJoint {
  // As in the file; end sites are named "<parent name>/End Site".
  std::string name;
  int parent = -1;  // index into BvhSkeleton::joints; -1 for the root
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  // file units, in the parent's frame
  std::vector<BvhChannel> channels;                  // file order; empty for end sites
  int first_channel = 0;  // index of channels[0] within one frame's values
  bool end_site = false;
};

// A parsed BVH file. Invariants (established by ParseBvh): joints[0] is the root, every parent
// index is smaller than its child's, values.size() == frame_count * ChannelCount(), and
// frame_time_s > 0.
struct BvhSkeleton {
  std::vector<BvhJoint> joints;
  int frame_count = 0;
  double frame_time_s = 0.0;
  // Frame-major channel values as written in the file (positions in file units, angles in
  // degrees): frame f's values start at f * ChannelCount().
  std::vector<double> values;

  [[nodiscard]] int ChannelCount() const;
  // The number of joints that are not end sites.
  [[nodiscard]] int JointCount() const;
  // (frame_count - 1) * frame_time_s.
  [[nodiscard]] double DurationS() const;
  // The raw values of frame f (0 <= f < frame_count).
  [[nodiscard]] std::span<const double> FrameValues(int frame) const;
  // Index of the joint with exactly this name, or -1.
  [[nodiscard]] int FindJoint(std::string_view name) const;
  // Indices of the direct children of joint j, in file order.
  [[nodiscard]] std::vector<int> Children(int joint) const;
};

// Parses BVH text. `source_name` (usually the file name) starts every error message, followed by
// the 1-based line number: "walk.bvh:12: expected '{' after 'JOINT LeftKnee', found 'OFFSET'".
// Errors (kCorruptData): a missing section or keyword, a malformed or non-finite number, an
// unknown channel name, a channel count that does not match the names listed, an unbalanced brace,
// a non-positive frame count or frame time, a frame line whose value count differs from the
// channel count, and fewer frame lines than declared (the message says the file is truncated).
// Lines after the declared number of frames are ignored (some exporters write one extra).
[[nodiscard]] Expected<BvhSkeleton> ParseBvh(std::string_view text, std::string_view source_name);

// Reads and parses a BVH file. kNotFound naming the path when it does not exist, kIo when it
// cannot be read, otherwise as ParseBvh with the file name as source name.
[[nodiscard]] Expected<BvhSkeleton> LoadBvh(const std::filesystem::path& path);

// A skeleton pose: the local transform of every joint (end sites included), in file units.
struct BvhPose {
  std::vector<Eigen::Vector3d> translations;  // offset + position channels, parent frame
  std::vector<Eigen::Quaterniond> rotations;  // unit, parent frame
};

// The pose stored in frame f (0 <= f < frame_count), following the kinematics above.
[[nodiscard]] BvhPose FramePose(const BvhSkeleton& skeleton, int frame);

// The rest pose: offsets only, no channel values (all rotations identity).
[[nodiscard]] BvhPose RestPose(const BvhSkeleton& skeleton);

// The pose at `time_s` seconds after frame 0: translations interpolated linearly and rotations
// spherically between the two nearest frames, so that angles wrapping at +-180 degrees interpolate
// the short way. Times outside [0, DurationS()] are clamped to the first or last frame.
[[nodiscard]] BvhPose SamplePose(const BvhSkeleton& skeleton, double time_s);

// `frame_count` poses at `fps` frames per second starting at `start_s` in the file's time, played
// at `speed` times real time: output frame i is SamplePose(start_s + speed * i / fps).
// Requires fps > 0, speed > 0, frame_count >= 0 (asserted).
[[nodiscard]] std::vector<BvhPose> ResampleMotion(const BvhSkeleton& skeleton, double fps,
                                                  int frame_count, double start_s,
                                                  double speed = 1.0);

// World transforms (file frame and units) of every joint for `pose`, indexed like joints.
[[nodiscard]] std::vector<Eigen::Isometry3d> ForwardKinematics(const BvhSkeleton& skeleton,
                                                               const BvhPose& pose);

}  // namespace swan::studio
