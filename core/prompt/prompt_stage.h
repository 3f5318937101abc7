// The `prompt` stage: user prompt -> PromptSpec (prompt.json).
// Backends: "rules" (offline, default) and "llm" (an OpenAI-compatible chat endpoint).
#pragma once

#include <string>

#include "core/common/params.h"
#include "core/pipeline/stage.h"

namespace swan {

struct PromptParams {
  std::string llm_url = "http://127.0.0.1:8080/v1/chat/completions";
  std::string llm_model = "qwen3.5-9b";
  double llm_timeout_s = 120.0;
  int llm_max_attempts = 3;
  double llm_temperature = 0.2;
};

const ParamTable<PromptParams>& PromptParamTable();

pipeline::StageDefinition PromptStageDefinition();

}  // namespace swan
