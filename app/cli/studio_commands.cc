#include "app/cli/command_set.h"

namespace swan::cli {

void AddStudioCommands(CommandSet& /*set*/) {}

}  // namespace swan::cli
