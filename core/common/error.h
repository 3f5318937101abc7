// Error handling for expected failures: every stage and I/O function returns Expected<T>.
//
// Programmer bugs are assertions; things a user can cause or fix (a missing file, an invalid
// parameter, an infeasible plan, an unreachable server) are an Error with a code that selects the
// CLI's exit status and a message that says what went wrong and what to change.
#pragma once

#include <string>
#include <string_view>
#include <tl/expected.hpp>

namespace swan {

enum class ErrorCode {
  kInvalidArgument,  // A command-line argument or API argument is malformed.
  kInvalidParams,    // A parameter value is out of range, of the wrong type, or unknown.
  kNotFound,         // A file, stage, backend or artifact does not exist.
  kIo,               // Reading or writing a file failed.
  kCorruptData,      // A file exists but its content is malformed or fails its checksum.
  kUnavailable,      // The requested stage or backend is not available in this build.
  kInfeasible,       // The problem has no solution within the given limits.
  kNetwork,          // A configured server could not be reached or answered badly.
  kDevice,           // Hardware (radio, drone) failed.
  kCancelled,        // The user cancelled the operation.
  kInternal,         // A bug: please report it.
};

// A stable, lower-case name for the code ("invalid-params"), used in JSON output.
std::string_view ErrorCodeName(ErrorCode code);

// The process exit status the CLI returns for this class of error (distinct per code, never 0).
int ExitStatusFor(ErrorCode code);

struct Error {
  ErrorCode code = ErrorCode::kInternal;
  // A complete sentence naming the file, field or value at fault and what to change.
  std::string message;

  // Returns a copy with `context` prepended ("reading project.json: ...").
  [[nodiscard]] Error WithContext(std::string_view context) const;
};

template <typename T>
using Expected = tl::expected<T, Error>;

inline tl::unexpected<Error> MakeError(ErrorCode code, std::string message) {
  return tl::unexpected<Error>(Error{code, std::move(message)});
}

}  // namespace swan
