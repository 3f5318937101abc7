// The `swan` subcommands. Each returns the process exit status (0 on success, ExitStatusFor the
// error class otherwise). main() only parses flags and dispatches here.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/pipeline/stage.h"

namespace swan::cli {

struct GlobalOptions {
  bool json = false;   // machine-readable output on stdout
  bool quiet = false;  // only warnings and errors on stderr
};

// `--group.name=value` (or `--group.name value`) parameter overrides, in command-line order.
struct ParamOverride {
  std::string name;  // "track.repel-weight"
  std::string value;
};

// Splits CLI11's unparsed arguments into overrides; kInvalidArgument on anything else.
Expected<std::vector<ParamOverride>> ParseOverrides(const std::vector<std::string>& extras);

struct RunOptions {
  std::filesystem::path project_dir;
  std::optional<std::string> prompt;
  std::optional<std::filesystem::path> video_file;  // import this file as the reference video
  // Film this named studio clip (studio::StudioClipNames): its subject, motion and set, and its
  // prompt unless `prompt` is given.
  std::optional<std::string> clip;
  std::string from;
  std::string to;
  bool force = false;
  std::vector<ParamOverride> overrides;
};

struct InitOptions {
  std::filesystem::path project_dir;
  std::optional<std::string> prompt;
  std::vector<ParamOverride> overrides;
};

int RunPipelineCommand(const pipeline::StageRegistry& registry, const GlobalOptions& global,
                       const RunOptions& options);
int ParamsCommand(const pipeline::StageRegistry& registry, const GlobalOptions& global,
                  const std::string& group);
int ProjectInitCommand(const pipeline::StageRegistry& registry, const GlobalOptions& global,
                       const InitOptions& options);
int ProjectShowCommand(const pipeline::StageRegistry& registry, const GlobalOptions& global,
                       const std::filesystem::path& project_dir);

// Prints `error` (stderr; also stdout as JSON with --json) and returns its exit status.
int ReportError(const GlobalOptions& global, const Error& error);

}  // namespace swan::cli
