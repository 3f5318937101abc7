// Logging goes to an injected sink; core code never prints.
#pragma once

#include <string_view>

namespace swan {

enum class LogLevel { kDebug, kInfo, kWarning, kError };

std::string_view LogLevelName(LogLevel level);

class LogSink {
 public:
  virtual ~LogSink() = default;
  virtual void Log(LogLevel level, std::string_view message) = 0;
};

// Discards everything; the default where no sink is given.
class NullLogSink final : public LogSink {
 public:
  void Log(LogLevel /*level*/, std::string_view /*message*/) override {}
};

}  // namespace swan
