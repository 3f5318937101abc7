// Runs the real `swan` executable (its path compiled in as SWAN_CLI_PATH) as a user would, in a
// test's temporary directory, capturing stdout, stderr and the exit status.
#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <string>

#include "core/common/atomic_file.h"
#include "tests/support/temp_dir.h"

namespace swan::testing {

struct CliResult {
  int status = -1;  // exit status; -1 if the process did not exit normally
  std::string out;
  std::string err;
};

// `args` is shell syntax (quote arguments with spaces). Standard input is /dev/null.
inline CliResult Swan(const TempDir& dir, const std::string& args) {
  const std::string out = (dir / "stdout.txt").string();
  const std::string err = (dir / "stderr.txt").string();
  const std::string command = "cd '" + dir.Path().string() + "' && '" SWAN_CLI_PATH "' " + args +
                              " >'" + out + "' 2>'" + err + "' </dev/null";
  const int raw = std::system(command.c_str());
  CliResult r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.out = ReadFileToString(out).value_or("");
  r.err = ReadFileToString(err).value_or("");
  return r;
}

}  // namespace swan::testing
