#include "app/cli/command_set.h"

namespace swan::cli {

void AddSimulateCommands(CommandSet& /*set*/) {}

}  // namespace swan::cli
