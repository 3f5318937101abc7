// `swan studio ...`: the studio's named clips from the command line, for engineers who need a
// reference video with ground truth without a project.
//
//   swan studio list                        the named clip names, one per line (--json: an array)
//   swan studio clip NAME -o DIR [--size WxH] [--frames N] [--model FILE]
//                                           renders clip NAME (video + ground truth) into DIR
//                                           (studio::SaveStudioClip's layout: DIR/video,
//                                           DIR/ground_truth). NAME "model" films the animated
//                                           3D model FILE instead of a named clip.
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "app/cli/command_set.h"
#include "app/cli/render_command.h"
#include "core/studio/studio_ground_truth.h"
#include "core/studio/studio_scene.h"
#include "render/studio/studio_renderer.h"

namespace swan::cli {
namespace {

struct ClipOptions {
  std::string name;
  std::filesystem::path output_dir;
  std::string size;  // empty: the clip's default
  int frames = 0;    // 0: the clip's default
  std::filesystem::path model_file;
};

int ListCommand(const GlobalOptions& global) {
  const auto names = studio::StudioClipNames();
  if (global.json) {
    std::cout << nlohmann::json{{"clips", names}}.dump() << "\n";
    return 0;
  }
  for (const auto& name : names) std::cout << name << "\n";
  return 0;
}

Expected<studio::StudioParams> ClipParams(const ClipOptions& options) {
  studio::StudioParams params;
  if (options.name == "model") {
    if (options.model_file.empty()) {
      return MakeError(ErrorCode::kInvalidArgument,
                       "`swan studio clip model` films an animated 3D model file: give it with "
                       "--model FILE (glTF/GLB, FBX, Collada, BVH)");
    }
    params.subject = studio::StudioSubject::kModel;
    params.model_file = options.model_file.string();
  } else {
    auto named = studio::StudioClipParams(options.name);
    if (!named) return named;
    params = *named;
    if (!options.model_file.empty()) {
      return MakeError(ErrorCode::kInvalidArgument, "--model is for the clip name 'model'; '" +
                                                        options.name +
                                                        "' is a named clip with its own subject");
    }
  }
  if (!options.size.empty()) {
    auto size = ParseImageSize(options.size);
    if (!size) return tl::unexpected(size.error());
    params.width_px = size->width;
    params.height_px = size->height;
  }
  if (options.frames != 0) {
    if (options.frames < 1 || options.frames > 10000) {
      return MakeError(ErrorCode::kInvalidArgument,
                       "--frames " + std::to_string(options.frames) + " must be in [1, 10000]");
    }
    params.frames = options.frames;
  }
  if (auto ok = params.Validate(); !ok) return tl::unexpected(ok.error());
  return params;
}

int ClipCommand(const GlobalOptions& global, const ClipOptions& options) {
  auto params = ClipParams(options);
  if (!params) return ReportError(global, params.error());
  auto scene = studio::BuildStudioScene(*params);
  if (!scene) return ReportError(global, scene.error());
  auto clip = render::RenderStudioClip(*scene);
  if (!clip) return ReportError(global, clip.error());
  if (auto ok = studio::SaveStudioClip(*clip, options.output_dir); !ok) {
    return ReportError(global, ok.error());
  }
  const std::string video_dir = (options.output_dir / "video").string();
  const std::string truth_dir = (options.output_dir / "ground_truth").string();
  if (global.json) {
    std::cout << nlohmann::json{{"clip", options.name},        {"width", params->width_px},
                                {"height", params->height_px}, {"frames", params->frames},
                                {"fps", params->fps},          {"parts", clip->truth.parts.size()},
                                {"video", video_dir},          {"ground_truth", truth_dir}}
                     .dump()
              << "\n";
  } else if (!global.quiet) {
    std::printf(
        "studio clip %s: %d frames of %dx%d at %g fps, %zu parts\n  video:        %s\n"
        "  ground truth: %s\n",
        options.name.c_str(), params->frames, params->width_px, params->height_px, params->fps,
        clip->truth.parts.size(), video_dir.c_str(), truth_dir.c_str());
  }
  return 0;
}

}  // namespace

void AddStudioCommands(CommandSet& set) {
  auto* studio_cmd =
      set.root->add_subcommand("studio", "The offline studio: named reference clips with truth");
  set.add_global_flags(studio_cmd);
  studio_cmd->require_subcommand(1);

  auto* list_cmd = studio_cmd->add_subcommand("list", "List the named studio clips");
  set.add_global_flags(list_cmd);
  set.Handle(list_cmd, [global = set.global] { return ListCommand(*global); });

  auto options = std::make_shared<ClipOptions>();
  auto* clip_cmd = studio_cmd->add_subcommand(
      "clip", "Render a named studio clip (video + ground truth) into a folder");
  set.add_global_flags(clip_cmd);
  clip_cmd->add_option("name", options->name, "Clip name (swan studio list), or 'model'")
      ->required();
  clip_cmd->add_option("-o,--output", options->output_dir, "Output folder")->required();
  clip_cmd->add_option("-s,--size", options->size, "Frame size WIDTHxHEIGHT (default 1280x720)");
  clip_cmd->add_option("--frames", options->frames, "Number of frames (default 81)");
  clip_cmd->add_option("--model", options->model_file,
                       "For the clip name 'model': the animated 3D model file to film");
  set.Handle(clip_cmd, [global = set.global, options] { return ClipCommand(*global, *options); });
}

}  // namespace swan::cli
