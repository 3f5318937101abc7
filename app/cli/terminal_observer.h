// Renders pipeline events for a person or a script: an updating progress bar on a terminal,
// plain timestamp-free lines otherwise (logs, CI). Writes to stderr so stdout stays clean for
// --json output.
#pragma once

#include <chrono>
#include <cstdio>
#include <string>

#include "core/pipeline/pipeline.h"

namespace swan::cli {

class TerminalObserver final : public pipeline::PipelineObserver {
 public:
  // quiet: only warnings and errors.
  TerminalObserver(std::FILE* out, bool quiet);

  void OnStageStarted(const pipeline::StageDefinition& stage, int index, int count) override;
  void OnProgress(const pipeline::StageDefinition& stage, double fraction,
                  std::string_view message) override;
  void OnStageFinished(const pipeline::StageReport& report) override;
  void OnLog(LogLevel level, std::string_view message) override;

 private:
  void ClearBar();

  std::FILE* out_;
  bool quiet_;
  bool tty_;
  bool bar_shown_ = false;
  int last_decile_ = -1;
  std::string last_message_;
  std::chrono::steady_clock::time_point last_draw_{};
};

}  // namespace swan::cli
