#include "app/cli/command_set.h"

namespace swan::cli {

void AddExportCommands(CommandSet& /*set*/) {}

}  // namespace swan::cli
