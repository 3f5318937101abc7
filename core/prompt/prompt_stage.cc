#include "core/prompt/prompt_stage.h"

#include <nlohmann/json.hpp>

#include "core/prompt/llm_expander.h"
#include "core/prompt/rule_expander.h"

namespace swan {

const ParamTable<PromptParams>& PromptParamTable() {
  static const auto table =
      ParamTable<PromptParams>("prompt")
          .String("llm_url", &PromptParams::llm_url,
                  "OpenAI-compatible chat completions URL (llm backend only); API key, if any, "
                  "from $SWAN_LLM_API_KEY")
          .String("llm_model", &PromptParams::llm_model, "Model name sent to the LLM server")
          .Double("llm_timeout_s", &PromptParams::llm_timeout_s, "s", 1.0, 3600.0,
                  "Time limit of one LLM request")
          .Int("llm_max_attempts", &PromptParams::llm_max_attempts, "", 1, 10,
               "Requests before giving up when answers are invalid (errors are fed back)")
          .Double("llm_temperature", &PromptParams::llm_temperature, "", 0.0, 2.0,
                  "Sampling temperature of the LLM");
  return table;
}

namespace {

Expected<pipeline::StageOutcome> Save(const Expected<PromptSpec>& spec,
                                      const pipeline::StageContext& ctx) {
  if (!spec) return tl::unexpected<Error>(spec.error());
  if (auto saved = SavePromptSpec(*spec, ctx.output_dir); !saved) {
    return tl::unexpected<Error>(saved.error());
  }
  pipeline::StageOutcome outcome;
  outcome.diagnostics.push_back(Diagnostic{Severity::kInfo, "prompt.segmentation", std::nullopt,
                                           std::nullopt,
                                           "segmentation prompt: " + spec->segmentation_prompt});
  return outcome;
}

}  // namespace

pipeline::StageDefinition PromptStageDefinition() {
  pipeline::StageDefinition stage;
  stage.name = "prompt";
  stage.title = "Prompt expansion";
  stage.doc = "Expands the user prompt into the paper's five-field structured prompt";
  stage.params = PromptParamTable().Schema();

  pipeline::StageBackend rules;
  rules.name = "rules";
  rules.doc = "Offline rules that enforce the paper's constraints (default)";
  rules.run = [](const pipeline::StageContext& ctx) -> Expected<pipeline::StageOutcome> {
    return Save(ExpandPromptWithRules(ctx.project.prompt), ctx);
  };

  pipeline::StageBackend llm;
  llm.name = "llm";
  llm.doc = "An OpenAI-compatible chat endpoint (llama.cpp server, Ollama, vLLM)";
  llm.run = [](const pipeline::StageContext& ctx) -> Expected<pipeline::StageOutcome> {
    auto params = PromptParamTable().FromJson(ctx.params);
    if (!params) return tl::unexpected<Error>(params.error());
    LlmOptions options;
    options.url = params->llm_url;
    options.model = params->llm_model;
    options.timeout_s = params->llm_timeout_s;
    options.max_attempts = params->llm_max_attempts;
    options.temperature = params->llm_temperature;
    return Save(ExpandPromptWithLlm(ctx.project.prompt, options, *ctx.log, ctx.progress), ctx);
  };
  stage.backends = {std::move(rules), std::move(llm)};
  stage.default_backend = "rules";
  stage.describe = [](const std::filesystem::path& dir) -> Expected<nlohmann::json> {
    auto spec = LoadPromptSpec(dir);
    if (!spec) return tl::unexpected<Error>(spec.error());
    return ToJson(*spec);
  };
  return stage;
}

}  // namespace swan
