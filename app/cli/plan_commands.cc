#include "app/cli/command_set.h"

namespace swan::cli {

void AddPlanCommands(CommandSet& /*set*/) {}

}  // namespace swan::cli
