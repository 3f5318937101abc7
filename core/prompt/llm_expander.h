// Prompt expansion by a large language model behind any OpenAI-compatible
// `/v1/chat/completions` endpoint (llama.cpp server, Ollama, vLLM), with our own system prompt.
//
// The answer must be one JSON object with exactly the five keys of kPromptJsonKeys. An invalid
// answer is sent back to the model with the validation error, up to `max_attempts` in all. The
// API key, if the server needs one, comes from the environment variable named by api_key_env and
// never from or into project files, artifacts or logs.
#pragma once

#include <string>
#include <string_view>

#include "core/common/error.h"
#include "core/common/log.h"
#include "core/common/progress.h"
#include "core/prompt/prompt_spec.h"

namespace swan {

struct LlmOptions {
  std::string url = "http://127.0.0.1:8080/v1/chat/completions";
  std::string model = "qwen3.5-9b";
  double timeout_s = 120.0;
  int max_attempts = 3;
  double temperature = 0.2;
  std::string api_key_env = "SWAN_LLM_API_KEY";
};

// The system prompt sent with every request (the paper's constraints, our wording).
std::string_view LlmSystemPrompt();

// kNetwork for an unreachable server, a timeout or a non-2xx status; kCorruptData when every
// attempt returned an invalid answer (the message quotes the last validation error); kCancelled.
Expected<PromptSpec> ExpandPromptWithLlm(std::string_view prompt, const LlmOptions& options,
                                         LogSink& log, const Progress& progress = {});

// Finds the JSON object in a model's reply: the reply itself, or inside ``` fences, or from the
// first '{' to the last '}'.
Expected<nlohmann::json> ExtractJsonObject(std::string_view reply);

}  // namespace swan
