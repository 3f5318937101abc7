// How the `swan` subcommands of each pipeline area attach to the command line. main() builds the
// root, `eval` and `bench` commands, then each area's Add*Commands adds its subcommands and a
// handler for each; main() runs the handler of the one that was parsed. Options live in objects
// the handlers own, so they outlive parsing.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <utility>
#include <vector>

#include "app/cli/commands.h"
#include "core/pipeline/stage.h"

namespace swan::cli {

struct CommandSet {
  CLI::App* root = nullptr;
  CLI::App* eval = nullptr;   // `swan eval <stage>`: quality against studio ground truth
  CLI::App* bench = nullptr;  // `swan bench <what>`: headline performance figures
  GlobalOptions* global = nullptr;
  const pipeline::StageRegistry* registry = nullptr;
  // Adds --json and --quiet to a subcommand (they are accepted before or after it).
  std::function<void(CLI::App*)> add_global_flags;
  std::vector<std::pair<CLI::App*, std::function<int()>>> handlers;

  // Runs `handler` when `cmd` is the parsed subcommand.
  void Handle(CLI::App* cmd, std::function<int()> handler) {
    handlers.emplace_back(cmd, std::move(handler));
  }
};

// One function per area; each lives in app/cli/<area>_commands.cc.
void AddSegmentCommands(CommandSet& set);   // eval segment, bench segment
void AddTrackCommands(CommandSet& set);     // eval track, bench track
void AddPlanCommands(CommandSet& set);      // bench plan
void AddShowCommands(CommandSet& set);      // eval show
void AddSafetyCommands(CommandSet& set);    // verify, bench safety
void AddSimulateCommands(CommandSet& set);  // simulate / report helpers
void AddExportCommands(CommandSet& set);    // export
void AddStudioCommands(CommandSet& set);    // studio model inspection

}  // namespace swan::cli
