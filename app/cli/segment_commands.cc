#include "app/cli/command_set.h"

namespace swan::cli {

void AddSegmentCommands(CommandSet& /*set*/) {}

}  // namespace swan::cli
