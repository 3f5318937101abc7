#include "app/cli/terminal_observer.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>

namespace swan::cli {
namespace {

// Redraw a terminal bar at most this often: drawing is cheap, but a stage may report progress
// thousands of times per second from worker threads.
constexpr std::chrono::milliseconds kRedrawInterval{100};
constexpr int kBarWidth = 30;

}  // namespace

TerminalObserver::TerminalObserver(std::FILE* out, bool quiet)
    : out_(out), quiet_(quiet), tty_(::isatty(::fileno(out)) != 0) {}

void TerminalObserver::ClearBar() {
  if (!bar_shown_) return;
  std::fprintf(out_, "\r\033[2K");
  bar_shown_ = false;
}

void TerminalObserver::OnStageStarted(const pipeline::StageDefinition& stage, int index,
                                      int count) {
  last_decile_ = -1;
  last_message_.clear();
  if (quiet_) return;
  ClearBar();
  std::fprintf(out_, "[%d/%d] %s: %s\n", index + 1, count, stage.name.c_str(), stage.title.c_str());
  std::fflush(out_);
}

void TerminalObserver::OnProgress(const pipeline::StageDefinition& stage, double fraction,
                                  std::string_view message) {
  if (quiet_) return;
  const auto now = std::chrono::steady_clock::now();
  if (tty_) {
    if (now - last_draw_ < kRedrawInterval && fraction < 1.0) return;
    last_draw_ = now;
    const int filled = static_cast<int>(std::lround(fraction * kBarWidth));
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.resize(kBarWidth, '-');
    std::fprintf(out_, "\r\033[2K  %-9s [%s] %3d%%  %.*s", stage.name.c_str(), bar.c_str(),
                 static_cast<int>(fraction * 100),
                 static_cast<int>(std::min<std::size_t>(message.size(), 60)), message.data());
    bar_shown_ = true;
  } else {
    // Plain output: one line per 10 % step or new message, so logs stay short.
    const int decile = static_cast<int>(fraction * 10);
    if (decile == last_decile_ && message == last_message_) return;
    last_decile_ = decile;
    last_message_ = message;
    std::fprintf(out_, "  %s %3d%% %.*s\n", stage.name.c_str(), static_cast<int>(fraction * 100),
                 static_cast<int>(message.size()), message.data());
  }
  std::fflush(out_);
}

void TerminalObserver::OnStageFinished(const pipeline::StageReport& report) {
  ClearBar();
  for (const auto& d : report.diagnostics) {
    if (quiet_ && d.severity == Severity::kInfo) continue;
    std::fprintf(out_, "  %s: %s\n", report.stage.c_str(), d.ToString().c_str());
  }
  if (quiet_) return;
  switch (report.status) {
    case pipeline::StageStatus::kComputed:
      std::fprintf(out_, "  %-9s computed in %.2f s -> %s\n", report.stage.c_str(), report.seconds,
                   report.dir.string().c_str());
      break;
    case pipeline::StageStatus::kCacheHit:
      std::fprintf(out_, "  %-9s cached (%s)\n", report.stage.c_str(), report.dir.string().c_str());
      break;
    case pipeline::StageStatus::kUnavailable:
      std::fprintf(out_, "  %-9s not available in this build\n", report.stage.c_str());
      break;
  }
  std::fflush(out_);
}

void TerminalObserver::OnLog(LogLevel level, std::string_view message) {
  if (quiet_ && level < LogLevel::kWarning) return;
  if (level == LogLevel::kDebug) return;
  ClearBar();
  std::fprintf(out_, "  %s: %.*s\n", std::string(LogLevelName(level)).c_str(),
               static_cast<int>(message.size()), message.data());
  std::fflush(out_);
}

}  // namespace swan::cli
