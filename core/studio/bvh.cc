#include "core/studio/bvh.h"

#include <algorithm>
#include <cassert>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <optional>
#include <utility>

#include "core/common/atomic_file.h"

namespace swan::studio {
namespace {

struct Token {
  std::string_view text;
  int line = 0;
};

// Splits the hierarchy part of the file into whitespace-separated tokens; '{', '}' and ':' are
// tokens of their own even when written against a word ("Frames:3069").
class Tokenizer {
 public:
  Tokenizer(std::string_view text, std::string_view source) : text_(text), source_(source) {}

  std::optional<Token> Peek() {
    SkipSpace();
    if (pos_ >= text_.size()) return std::nullopt;
    std::size_t end = pos_;
    if (IsPunct(text_[end])) {
      ++end;
    } else {
      while (end < text_.size() && !IsSpace(text_[end]) && !IsPunct(text_[end])) ++end;
    }
    return Token{text_.substr(pos_, end - pos_), line_};
  }

  std::optional<Token> Next() {
    auto token = Peek();
    if (token) pos_ += token->text.size();
    return token;
  }

  // The remaining tokens on the current token's line, up to (not including) a '{', joined by
  // single spaces; used for joint names, which some writers spell with spaces.
  std::string RestOfLineName() {
    std::string name;
    SkipSpace();
    const int line = line_;
    while (auto token = Peek()) {
      if (token->line != line || token->text == "{" || token->text == "}") break;
      if (!name.empty()) name.push_back(' ');
      name.append(token->text);
      Next();
    }
    return name;
  }

  [[nodiscard]] int Line() const { return line_; }
  // Byte offset of the first character after the last token returned.
  [[nodiscard]] std::size_t Position() const { return pos_; }

  tl::unexpected<Error> Fail(int line, const std::string& what) const {
    return MakeError(ErrorCode::kCorruptData,
                     std::string(source_) + ":" + std::to_string(line) + ": " + what);
  }

 private:
  static bool IsSpace(char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v';
  }
  static bool IsPunct(char c) { return c == '{' || c == '}' || c == ':'; }

  void SkipSpace() {
    while (pos_ < text_.size() && IsSpace(text_[pos_])) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
  }

  std::string_view text_;
  std::string_view source_;
  std::size_t pos_ = 0;
  int line_ = 1;
};

std::string Quoted(std::string_view text) { return "'" + std::string(text) + "'"; }

std::optional<double> ParseNumber(std::string_view text) {
  // from_chars rejects a leading '+', which some writers emit.
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  double value = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(value)) {
    return std::nullopt;
  }
  return value;
}

std::optional<BvhChannel> ParseChannel(std::string_view text) {
  if (text == "Xposition") return BvhChannel::kXposition;
  if (text == "Yposition") return BvhChannel::kYposition;
  if (text == "Zposition") return BvhChannel::kZposition;
  if (text == "Xrotation") return BvhChannel::kXrotation;
  if (text == "Yrotation") return BvhChannel::kYrotation;
  if (text == "Zrotation") return BvhChannel::kZrotation;
  return std::nullopt;
}

class HierarchyParser {
 public:
  HierarchyParser(Tokenizer& tokens, BvhSkeleton& skeleton)
      : tokens_(tokens), skeleton_(skeleton) {}

  Expected<void> ParseRoot() {
    auto header = tokens_.Next();
    if (!header || header->text != "HIERARCHY") {
      return tokens_.Fail(
          header ? header->line : tokens_.Line(),
          "expected 'HIERARCHY' at the start of the file, found " + Describe(header));
    }
    auto root = tokens_.Next();
    if (!root || root->text != "ROOT") {
      return tokens_.Fail(root ? root->line : tokens_.Line(),
                          "expected 'ROOT' after 'HIERARCHY', found " + Describe(root));
    }
    return ParseJoint(-1, "ROOT", root->line);
  }

 private:
  static std::string Describe(const std::optional<Token>& token) {
    return token ? Quoted(token->text) : std::string("the end of the file");
  }

  Expected<void> Expect(std::string_view what, std::string_view context) {
    auto token = tokens_.Next();
    if (!token || token->text != what) {
      return tokens_.Fail(
          token ? token->line : tokens_.Line(),
          "expected " + Quoted(what) + " " + std::string(context) + ", found " + Describe(token));
    }
    return {};
  }

  Expected<double> Number(std::string_view context) {
    auto token = tokens_.Next();
    if (!token) {
      return tokens_.Fail(tokens_.Line(), "expected a number " + std::string(context) +
                                              ", found the end of the file");
    }
    auto value = ParseNumber(token->text);
    if (!value) {
      return tokens_.Fail(token->line, "expected a number " + std::string(context) + ", found " +
                                           Quoted(token->text));
    }
    return *value;
  }

  Expected<Eigen::Vector3d> Offset(const std::string& owner) {
    if (auto ok = Expect("OFFSET", "as the first entry of " + owner); !ok) {
      return tl::unexpected(ok.error());
    }
    Eigen::Vector3d offset;
    for (int k = 0; k < 3; ++k) {
      auto value = Number("in the OFFSET of " + owner);
      if (!value) return tl::unexpected(value.error());
      offset[k] = *value;
    }
    return offset;
  }

  Expected<void> Channels(BvhJoint& joint, const std::string& owner) {
    auto keyword = tokens_.Next();
    if (!keyword || keyword->text != "CHANNELS") {
      return tokens_.Fail(
          keyword ? keyword->line : tokens_.Line(),
          "expected 'CHANNELS' after the OFFSET of " + owner + ", found " + Describe(keyword));
    }
    auto count_token = tokens_.Next();
    const auto count = count_token ? ParseNumber(count_token->text) : std::nullopt;
    if (!count || *count < 0 || *count > 6 || std::floor(*count) != *count) {
      return tokens_.Fail(count_token ? count_token->line : keyword->line,
                          "expected a channel count from 0 to 6 after 'CHANNELS' in " + owner +
                              ", found " + Describe(count_token));
    }
    for (int k = 0; k < static_cast<int>(*count); ++k) {
      auto name = tokens_.Next();
      const auto channel = name ? ParseChannel(name->text) : std::nullopt;
      if (!channel) {
        return tokens_.Fail(name ? name->line : keyword->line,
                            "CHANNELS of " + owner + " lists " + std::to_string(k) + " of " +
                                std::to_string(static_cast<int>(*count)) + " channel names, then " +
                                Describe(name) +
                                " (expected one of Xposition Yposition Zposition Xrotation "
                                "Yrotation Zrotation)");
      }
      if (std::find(joint.channels.begin(), joint.channels.end(), *channel) !=
          joint.channels.end()) {
        return tokens_.Fail(name->line,
                            "CHANNELS of " + owner + " lists " + Quoted(name->text) + " twice");
      }
      joint.channels.push_back(*channel);
    }
    joint.first_channel = channel_count_;
    channel_count_ += static_cast<int>(joint.channels.size());
    return {};
  }

  // Parses "<name> { OFFSET ... CHANNELS ... children }" after the ROOT or JOINT keyword.
  Expected<void> ParseJoint(int parent, std::string_view keyword, int keyword_line) {
    BvhJoint joint;
    joint.name = tokens_.RestOfLineName();
    if (joint.name.empty()) {
      return tokens_.Fail(keyword_line, "expected a joint name after " + Quoted(keyword));
    }
    const std::string owner = std::string(keyword) + " " + joint.name;
    joint.parent = parent;
    if (auto ok = Expect("{", "after " + Quoted(owner)); !ok) return ok;
    auto offset = Offset(owner);
    if (!offset) return tl::unexpected(offset.error());
    joint.offset = *offset;
    if (auto ok = Channels(joint, owner); !ok) return ok;
    const int index = static_cast<int>(skeleton_.joints.size());
    skeleton_.joints.push_back(std::move(joint));

    while (true) {
      auto token = tokens_.Next();
      if (!token) {
        return tokens_.Fail(tokens_.Line(), "the file ends inside " + Quoted(owner) +
                                                " (missing '}'; the file may be truncated)");
      }
      if (token->text == "}") return {};
      if (token->text == "JOINT") {
        if (auto ok = ParseJoint(index, "JOINT", token->line); !ok) return ok;
      } else if (token->text == "End") {
        if (auto ok = ParseEndSite(index, token->line); !ok) return ok;
      } else {
        return tokens_.Fail(token->line, "expected 'JOINT', 'End Site' or '}' in " + Quoted(owner) +
                                             ", found " + Quoted(token->text));
      }
    }
  }

  Expected<void> ParseEndSite(int parent, int line) {
    const std::string owner = "the End Site of " + skeleton_.joints[parent].name;
    if (auto ok = Expect("Site", "after 'End' in " + skeleton_.joints[parent].name); !ok) {
      return ok;
    }
    if (auto ok = Expect("{", "after 'End Site' (line " + std::to_string(line) + ")"); !ok) {
      return ok;
    }
    auto offset = Offset(owner);
    if (!offset) return tl::unexpected(offset.error());
    if (auto ok = Expect("}", "to close " + owner); !ok) return ok;
    BvhJoint site;
    site.name = skeleton_.joints[parent].name + "/End Site";
    site.parent = parent;
    site.offset = *offset;
    site.first_channel = channel_count_;
    site.end_site = true;
    skeleton_.joints.push_back(std::move(site));
    return {};
  }

  Tokenizer& tokens_;
  BvhSkeleton& skeleton_;
  int channel_count_ = 0;
};

// Parses the frame lines of the MOTION section, one frame per non-blank line.
Expected<void> ParseFrames(std::string_view text, std::size_t pos, int line,
                           std::string_view source, BvhSkeleton& skeleton) {
  const int channels = skeleton.ChannelCount();
  const std::size_t total =
      static_cast<std::size_t>(skeleton.frame_count) * static_cast<std::size_t>(channels);
  skeleton.values.clear();
  skeleton.values.reserve(total);
  auto fail = [&](int at, const std::string& what) {
    return MakeError(ErrorCode::kCorruptData,
                     std::string(source) + ":" + std::to_string(at) + ": " + what);
  };
  // The rest of the "Frame Time" line must be empty.
  bool first_line = true;
  int frame = 0;
  // Lines after the declared frames are ignored: some exporters (Boxing_Toes.bvh among them)
  // write one frame more than they declare.
  while (pos < text.size() && frame < skeleton.frame_count) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view row = text.substr(pos, end - pos);
    int count = 0;
    std::size_t k = 0;
    while (k < row.size()) {
      while (k < row.size() && (row[k] == ' ' || row[k] == '\t' || row[k] == '\r')) ++k;
      if (k >= row.size()) break;
      std::size_t stop = k;
      while (stop < row.size() && row[stop] != ' ' && row[stop] != '\t' && row[stop] != '\r') {
        ++stop;
      }
      const std::string_view word = row.substr(k, stop - k);
      if (first_line) {
        return fail(line, "unexpected " + Quoted(word) + " after the frame time");
      }
      const auto value = ParseNumber(word);
      if (!value) {
        return fail(line, "frame " + std::to_string(frame) + ": " + Quoted(word) +
                              " is not a finite number");
      }
      if (count < channels) skeleton.values.push_back(*value);
      ++count;
      k = stop;
    }
    if (count > 0 && count != channels) {
      return fail(line, "frame " + std::to_string(frame) + " has " + std::to_string(count) +
                            " values, but the hierarchy declares " + std::to_string(channels) +
                            " channels" +
                            (end >= text.size() ? " (the file may be truncated)" : ""));
    }
    if (count > 0) ++frame;
    first_line = false;
    pos = end + 1;
    ++line;
  }
  if (frame < skeleton.frame_count) {
    return fail(line - 1, "motion data ends after " + std::to_string(frame) + " of " +
                              std::to_string(skeleton.frame_count) +
                              " frames (the file is truncated)");
  }
  return {};
}

Eigen::Quaterniond ChannelRotation(const BvhJoint& joint, std::span<const double> values) {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  for (std::size_t k = 0; k < joint.channels.size(); ++k) {
    const double angle = values[static_cast<std::size_t>(joint.first_channel) + k] * M_PI / 180.0;
    switch (joint.channels[k]) {
      case BvhChannel::kXrotation:
        rotation = rotation * Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitX());
        break;
      case BvhChannel::kYrotation:
        rotation = rotation * Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitY());
        break;
      case BvhChannel::kZrotation:
        rotation = rotation * Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ());
        break;
      default:
        break;
    }
  }
  return rotation.normalized();
}

Eigen::Vector3d ChannelTranslation(const BvhJoint& joint, std::span<const double> values) {
  Eigen::Vector3d translation = joint.offset;
  for (std::size_t k = 0; k < joint.channels.size(); ++k) {
    const double value = values[static_cast<std::size_t>(joint.first_channel) + k];
    switch (joint.channels[k]) {
      case BvhChannel::kXposition:
        translation.x() += value;
        break;
      case BvhChannel::kYposition:
        translation.y() += value;
        break;
      case BvhChannel::kZposition:
        translation.z() += value;
        break;
      default:
        break;
    }
  }
  return translation;
}

}  // namespace

int BvhSkeleton::ChannelCount() const {
  int count = 0;
  for (const auto& joint : joints) count += static_cast<int>(joint.channels.size());
  return count;
}

int BvhSkeleton::JointCount() const {
  return static_cast<int>(
      std::count_if(joints.begin(), joints.end(), [](const BvhJoint& j) { return !j.end_site; }));
}

double BvhSkeleton::DurationS() const {
  return frame_count > 0 ? (frame_count - 1) * frame_time_s : 0.0;
}

std::span<const double> BvhSkeleton::FrameValues(int frame) const {
  assert(frame >= 0 && frame < frame_count);
  const auto channels = static_cast<std::size_t>(ChannelCount());
  return std::span<const double>(values).subspan(static_cast<std::size_t>(frame) * channels,
                                                 channels);
}

int BvhSkeleton::FindJoint(std::string_view name) const {
  for (std::size_t j = 0; j < joints.size(); ++j) {
    if (joints[j].name == name) return static_cast<int>(j);
  }
  return -1;
}

std::vector<int> BvhSkeleton::Children(int joint) const {
  std::vector<int> children;
  for (std::size_t j = 0; j < joints.size(); ++j) {
    if (joints[j].parent == joint) children.push_back(static_cast<int>(j));
  }
  return children;
}

Expected<BvhSkeleton> ParseBvh(std::string_view text, std::string_view source_name) {
  BvhSkeleton skeleton;
  Tokenizer tokens(text, source_name);
  HierarchyParser hierarchy(tokens, skeleton);
  if (auto ok = hierarchy.ParseRoot(); !ok) return tl::unexpected(ok.error());

  auto expect = [&](std::string_view word, std::string_view context) -> Expected<Token> {
    auto token = tokens.Next();
    if (!token || token->text != word) {
      return tokens.Fail(token ? token->line : tokens.Line(),
                         "expected " + Quoted(word) + " " + std::string(context) + ", found " +
                             (token ? Quoted(token->text) : std::string("the end of the file")));
    }
    return *token;
  };
  if (auto t = expect("MOTION", "after the hierarchy"); !t) return tl::unexpected(t.error());
  if (auto t = expect("Frames", "after 'MOTION'"); !t) return tl::unexpected(t.error());
  if (auto t = expect(":", "after 'Frames'"); !t) return tl::unexpected(t.error());
  auto frames_token = tokens.Next();
  const auto frames = frames_token ? ParseNumber(frames_token->text) : std::nullopt;
  if (!frames || *frames < 1 || std::floor(*frames) != *frames || *frames > 1e8) {
    return tokens.Fail(frames_token ? frames_token->line : tokens.Line(),
                       "expected a positive whole frame count after 'Frames:', found " +
                           (frames_token ? Quoted(frames_token->text) : "the end of the file"));
  }
  skeleton.frame_count = static_cast<int>(*frames);
  if (auto t = expect("Frame", "after the frame count"); !t) return tl::unexpected(t.error());
  if (auto t = expect("Time", "after 'Frame'"); !t) return tl::unexpected(t.error());
  if (auto t = expect(":", "after 'Frame Time'"); !t) return tl::unexpected(t.error());
  auto time_token = tokens.Next();
  const auto frame_time = time_token ? ParseNumber(time_token->text) : std::nullopt;
  if (!frame_time || *frame_time <= 0.0) {
    return tokens.Fail(time_token ? time_token->line : tokens.Line(),
                       "expected a positive frame time in seconds after 'Frame Time:', found " +
                           (time_token ? Quoted(time_token->text) : "the end of the file"));
  }
  skeleton.frame_time_s = *frame_time;
  if (auto ok = ParseFrames(text, tokens.Position(), time_token->line, source_name, skeleton);
      !ok) {
    return tl::unexpected(ok.error());
  }
  return skeleton;
}

Expected<BvhSkeleton> LoadBvh(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    return MakeError(ErrorCode::kNotFound,
                     "motion-capture file " + path.string() + " does not exist");
  }
  auto text = ReadFileToString(path);
  if (!text) return tl::unexpected(text.error().WithContext("reading " + path.string()));
  return ParseBvh(*text, path.filename().string());
}

BvhPose FramePose(const BvhSkeleton& skeleton, int frame) {
  const auto values = skeleton.FrameValues(frame);
  BvhPose pose;
  pose.translations.reserve(skeleton.joints.size());
  pose.rotations.reserve(skeleton.joints.size());
  for (const auto& joint : skeleton.joints) {
    pose.translations.push_back(ChannelTranslation(joint, values));
    pose.rotations.push_back(ChannelRotation(joint, values));
  }
  return pose;
}

BvhPose RestPose(const BvhSkeleton& skeleton) {
  BvhPose pose;
  for (const auto& joint : skeleton.joints) {
    pose.translations.push_back(joint.offset);
    pose.rotations.push_back(Eigen::Quaterniond::Identity());
  }
  return pose;
}

BvhPose SamplePose(const BvhSkeleton& skeleton, double time_s) {
  assert(skeleton.frame_count > 0);
  const double position = std::clamp(time_s / skeleton.frame_time_s, 0.0,
                                     static_cast<double>(skeleton.frame_count - 1));
  const int lower = static_cast<int>(std::floor(position));
  const int upper = std::min(lower + 1, skeleton.frame_count - 1);
  const double w = position - lower;
  BvhPose a = FramePose(skeleton, lower);
  if (upper == lower || w == 0.0) return a;
  const BvhPose b = FramePose(skeleton, upper);
  for (std::size_t j = 0; j < a.rotations.size(); ++j) {
    a.translations[j] = (1.0 - w) * a.translations[j] + w * b.translations[j];
    // Eigen's slerp takes the shorter arc (it flips the sign of a negative dot product).
    a.rotations[j] = a.rotations[j].slerp(w, b.rotations[j]).normalized();
  }
  return a;
}

std::vector<BvhPose> ResampleMotion(const BvhSkeleton& skeleton, double fps, int frame_count,
                                    double start_s, double speed) {
  assert(fps > 0.0 && speed > 0.0 && frame_count >= 0);
  std::vector<BvhPose> poses;
  poses.reserve(static_cast<std::size_t>(frame_count));
  for (int i = 0; i < frame_count; ++i) {
    poses.push_back(SamplePose(skeleton, start_s + speed * i / fps));
  }
  return poses;
}

std::vector<Eigen::Isometry3d> ForwardKinematics(const BvhSkeleton& skeleton, const BvhPose& pose) {
  assert(pose.rotations.size() == skeleton.joints.size());
  std::vector<Eigen::Isometry3d> world(skeleton.joints.size());
  for (std::size_t j = 0; j < skeleton.joints.size(); ++j) {
    Eigen::Isometry3d local = Eigen::Isometry3d::Identity();
    local.translation() = pose.translations[j];
    local.linear() = pose.rotations[j].toRotationMatrix();
    const int parent = skeleton.joints[j].parent;
    world[j] = parent < 0 ? local : world[static_cast<std::size_t>(parent)] * local;
  }
  return world;
}

}  // namespace swan::studio
