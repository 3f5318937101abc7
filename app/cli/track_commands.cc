#include "app/cli/command_set.h"

namespace swan::cli {

void AddTrackCommands(CommandSet& /*set*/) {}

}  // namespace swan::cli
