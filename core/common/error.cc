#include "core/common/error.h"

namespace swan {

std::string_view ErrorCodeName(ErrorCode code) {
  switch (code) {
    case ErrorCode::kInvalidArgument:
      return "invalid-argument";
    case ErrorCode::kInvalidParams:
      return "invalid-params";
    case ErrorCode::kNotFound:
      return "not-found";
    case ErrorCode::kIo:
      return "io";
    case ErrorCode::kCorruptData:
      return "corrupt-data";
    case ErrorCode::kUnavailable:
      return "unavailable";
    case ErrorCode::kInfeasible:
      return "infeasible";
    case ErrorCode::kNetwork:
      return "network";
    case ErrorCode::kDevice:
      return "device";
    case ErrorCode::kCancelled:
      return "cancelled";
    case ErrorCode::kInternal:
      return "internal";
  }
  return "internal";
}

int ExitStatusFor(ErrorCode code) {
  // 1 is left for "generic failure" of shells and 2 for usage errors (CLI11's convention), so
  // scripts can tell an invalid parameter from an unreadable file from an infeasible show.
  switch (code) {
    case ErrorCode::kInvalidArgument:
      return 2;
    case ErrorCode::kInvalidParams:
      return 3;
    case ErrorCode::kNotFound:
      return 4;
    case ErrorCode::kIo:
      return 5;
    case ErrorCode::kCorruptData:
      return 6;
    case ErrorCode::kUnavailable:
      return 7;
    case ErrorCode::kInfeasible:
      return 8;
    case ErrorCode::kNetwork:
      return 9;
    case ErrorCode::kDevice:
      return 10;
    case ErrorCode::kCancelled:
      return 130;
    case ErrorCode::kInternal:
      return 70;
  }
  return 70;
}

Error Error::WithContext(std::string_view context) const {
  Error e = *this;
  e.message = std::string(context) + ": " + message;
  return e;
}

}  // namespace swan
