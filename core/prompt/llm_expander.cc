#include "core/prompt/llm_expander.h"

#include <cstdlib>
#include <nlohmann/json.hpp>

#include "core/net/http_client.h"

namespace swan {
namespace {

constexpr std::string_view kSystemPrompt = R"(You are a film director planning a single 5-second shot for a generative video model. The video will be segmented and its subject tracked point by point, so the shot must make that easy.

Answer with ONE flat JSON object and nothing else: no prose, no markdown, no nesting. It has exactly these five keys, each a string:
- "Cinematic Enhancement": time of day and lighting. Prefer daytime with flat, soft, diffused light and no strong shadows or reflections.
- "Camera Angle and Shot Type": a full or medium-full shot with the subject 100% visible and prominently sized. Prefer an orthogonal side (profile) view. If the subject moves through space, use a parallel tracking shot that keeps it in frame.
- "Scene Description": the starting pose only. In a side view the subject faces right. A static, uncluttered background with strong contrast; no grass, dust, smoke or water that could hide part of the subject.
- "Motion Description": the motion, step by step.
- "Segmentation Prompt": a short noun phrase for the subject with an indefinite article, e.g. "an orange cat".

Example for "a cat walking on a wall":
{"Cinematic Enhancement": "Overcast daytime, soft diffused light, no harsh shadows", "Camera Angle and Shot Type": "Full shot, parallel tracking shot, side view, the cat fully visible and large in frame", "Scene Description": "An orange cat standing on a plain brick wall, seen from the side facing right, in front of a plain pale sky", "Motion Description": "The cat walks to the right along the wall with a steady gait, tail raised", "Segmentation Prompt": "an orange cat"})";

// Keeps error messages readable when a server sends a huge or binary body.
std::string Excerpt(std::string_view text) {
  constexpr std::size_t kMax = 300;
  std::string out(text.substr(0, kMax));
  if (text.size() > kMax) out += "...";
  return out;
}

}  // namespace

std::string_view LlmSystemPrompt() { return kSystemPrompt; }

Expected<nlohmann::json> ExtractJsonObject(std::string_view reply) {
  auto parse = [](std::string_view text) {
    return nlohmann::json::parse(text.begin(), text.end(), nullptr, false);
  };
  if (auto j = parse(reply); !j.is_discarded() && j.is_object()) return j;
  const auto first = reply.find('{');
  const auto last = reply.rfind('}');
  if (first != std::string_view::npos && last != std::string_view::npos && last > first) {
    if (auto j = parse(reply.substr(first, last - first + 1)); !j.is_discarded() && j.is_object()) {
      return j;
    }
  }
  return MakeError(ErrorCode::kCorruptData,
                   "the reply is not a JSON object: \"" + Excerpt(reply) + "\"");
}

Expected<PromptSpec> ExpandPromptWithLlm(std::string_view prompt, const LlmOptions& options,
                                         LogSink& log, const Progress& progress) {
  nlohmann::json messages = nlohmann::json::array(
      {{{"role", "system"}, {"content", std::string(kSystemPrompt)}},
       {{"role", "user"}, {"content", std::string(prompt)}}});
  HttpRequest request;
  request.method = "POST";
  request.url = options.url;
  request.timeout_s = options.timeout_s;
  request.headers = {{"Content-Type", "application/json"}};
  if (const char* key = std::getenv(options.api_key_env.c_str()); key && *key) {
    request.headers.emplace_back("Authorization", std::string("Bearer ") + key);
  }
  std::string last_problem;
  for (int attempt = 1; attempt <= options.max_attempts; ++attempt) {
    if (progress.IsCancelled()) return MakeError(ErrorCode::kCancelled, "cancelled by the user");
    progress.Report(static_cast<double>(attempt - 1) / options.max_attempts,
                    "asking the LLM (attempt " + std::to_string(attempt) + ")");
    request.body = nlohmann::json{{"model", options.model},
                                  {"messages", messages},
                                  {"temperature", options.temperature},
                                  {"stream", false}}
                       .dump();
    auto response = SendHttp(request, progress);
    if (!response) {
      if (response.error().code != ErrorCode::kNetwork) return tl::unexpected<Error>(response.error());
      return MakeError(ErrorCode::kNetwork,
                       "the LLM server is not reachable (" + response.error().message +
                           "); start an OpenAI-compatible server there (llama.cpp `llama-server`, "
                           "Ollama, vLLM), set --prompt.llm-url, or use --prompt.backend=rules");
    }
    if (response->status < 200 || response->status >= 300) {
      return MakeError(ErrorCode::kNetwork, "the LLM server at " + options.url + " answered HTTP " +
                                                std::to_string(response->status) + ": " +
                                                Excerpt(response->body));
    }
    const auto envelope = nlohmann::json::parse(response->body, nullptr, false);
    std::string content;
    if (envelope.is_object() && envelope.contains("choices") && envelope["choices"].is_array() &&
        !envelope["choices"].empty() && envelope["choices"][0].is_object() &&
        envelope["choices"][0].contains("message") &&
        envelope["choices"][0]["message"].is_object() &&
        envelope["choices"][0]["message"].value("content", nlohmann::json()).is_string()) {
      content = envelope["choices"][0]["message"]["content"].get<std::string>();
    } else {
      return MakeError(ErrorCode::kNetwork,
                       "the server at " + options.url +
                           " did not answer like an OpenAI-compatible chat endpoint "
                           "(no choices[0].message.content): " + Excerpt(response->body));
    }
    auto object = ExtractJsonObject(content);
    Expected<PromptSpec> spec =
        object ? PromptSpecFromLlmJson(*object, std::string(prompt))
               : Expected<PromptSpec>(tl::unexpected<Error>(object.error()));
    if (spec) {
      progress.Report(1.0, "structured prompt ready");
      return spec;
    }
    last_problem = spec.error().message;
    log.Log(LogLevel::kWarning, "LLM answer " + std::to_string(attempt) + " was invalid (" +
                                    last_problem + "); asking again");
    messages.push_back({{"role", "assistant"}, {"content", content}});
    messages.push_back(
        {{"role", "user"},
         {"content", "Your answer was invalid: " + last_problem +
                         ". Reply with only the JSON object with exactly the five keys "
                         "\"Cinematic Enhancement\", \"Camera Angle and Shot Type\", \"Scene "
                         "Description\", \"Motion Description\" and \"Segmentation Prompt\"."}});
  }
  return MakeError(ErrorCode::kCorruptData,
                   "the LLM gave no valid structured prompt in " +
                       std::to_string(options.max_attempts) + " attempts (last problem: " +
                       last_problem + "); try again, raise --prompt.llm-max-attempts, or use "
                       "--prompt.backend=rules");
}

}  // namespace swan
