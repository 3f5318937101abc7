#include "app/cli/command_set.h"

namespace swan::cli {

void AddSafetyCommands(CommandSet& /*set*/) {}

}  // namespace swan::cli
