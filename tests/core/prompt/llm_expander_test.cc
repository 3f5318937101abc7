#include "core/prompt/llm_expander.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "tests/support/fake_http_server.h"

namespace swan {
namespace {

using swan::testing::FakeHttpRequest;
using swan::testing::FakeHttpResponse;
using swan::testing::FakeHttpServer;

class RecordingLog : public LogSink {
 public:
  void Log(LogLevel, std::string_view m) override { lines.emplace_back(m); }
  std::vector<std::string> lines;
};

std::string Completion(const std::string& content) {
  return nlohmann::json{{"choices", {{{"message", {{"role", "assistant"}, {"content", content}}}}}}}
      .dump();
}

std::string ValidAnswer() {
  nlohmann::json j;
  for (const char* key : kPromptJsonKeys) j[key] = std::string("about ") + key;
  j["Segmentation Prompt"] = "a white horse";
  return "```json\n" + j.dump() + "\n```";
}

LlmOptions OptionsFor(const FakeHttpServer& server) {
  LlmOptions o;
  o.url = server.Url("/v1/chat/completions");
  o.timeout_s = 10;
  return o;
}

TEST(ExpandPromptWithLlm, SendsOurSystemPromptAndParsesAFencedAnswer) {
  FakeHttpServer server([](const FakeHttpRequest&) { return FakeHttpResponse{200, Completion(ValidAnswer())}; });
  RecordingLog log;
  auto spec = ExpandPromptWithLlm("a white horse galloping", OptionsFor(server), log);
  ASSERT_TRUE(spec) << spec.error().message;
  EXPECT_EQ(spec->segmentation_prompt, "a white horse");
  const auto requests = server.Requests();
  ASSERT_EQ(requests.size(), 1u);
  EXPECT_EQ(requests[0].method, "POST");
  EXPECT_EQ(requests[0].path, "/v1/chat/completions");
  const auto body = nlohmann::json::parse(requests[0].body);
  EXPECT_EQ(body["messages"][0]["role"], "system");
  EXPECT_EQ(body["messages"][0]["content"], std::string(LlmSystemPrompt()));
  EXPECT_EQ(body["messages"][1]["content"], "a white horse galloping");
}

TEST(ExpandPromptWithLlm, FeedsTheValidationErrorBackAndRetries) {
  int calls = 0;
  FakeHttpServer server([&calls](const FakeHttpRequest&) {
    ++calls;
    return FakeHttpResponse{200, Completion(calls == 1 ? R"({"Cinematic Enhancement": "x"})"
                                                       : ValidAnswer())};
  });
  RecordingLog log;
  auto spec = ExpandPromptWithLlm("a horse", OptionsFor(server), log);
  ASSERT_TRUE(spec) << spec.error().message;
  const auto requests = server.Requests();
  ASSERT_EQ(requests.size(), 2u);
  const auto second = nlohmann::json::parse(requests[1].body);
  ASSERT_EQ(second["messages"].size(), 4u);
  EXPECT_EQ(second["messages"][2]["role"], "assistant");
  const std::string feedback = second["messages"][3]["content"];
  EXPECT_NE(feedback.find("lacks the key"), std::string::npos) << feedback;
  ASSERT_FALSE(log.lines.empty());
}

TEST(ExpandPromptWithLlm, GivesUpAfterTheAttemptLimitWithTheLastProblem) {
  FakeHttpServer server([](const FakeHttpRequest&) { return FakeHttpResponse{200, Completion("I cannot help.")}; });
  RecordingLog log;
  LlmOptions options = OptionsFor(server);
  options.max_attempts = 2;
  auto spec = ExpandPromptWithLlm("a horse", options, log);
  ASSERT_FALSE(spec);
  EXPECT_EQ(spec.error().code, ErrorCode::kCorruptData);
  EXPECT_NE(spec.error().message.find("2 attempts"), std::string::npos);
  EXPECT_EQ(server.Requests().size(), 2u);
}

TEST(ExpandPromptWithLlm, AServerErrorOrANonChatAnswerIsANetworkError) {
  FakeHttpServer failing([](const FakeHttpRequest&) { return FakeHttpResponse{500, "model not loaded"}; });
  RecordingLog log;
  auto spec = ExpandPromptWithLlm("a horse", OptionsFor(failing), log);
  ASSERT_FALSE(spec);
  EXPECT_EQ(spec.error().code, ErrorCode::kNetwork);
  EXPECT_NE(spec.error().message.find("HTTP 500"), std::string::npos);
  EXPECT_NE(spec.error().message.find("model not loaded"), std::string::npos);

  FakeHttpServer odd([](const FakeHttpRequest&) { return FakeHttpResponse{200, "<html>hi</html>"}; });
  auto spec2 = ExpandPromptWithLlm("a horse", OptionsFor(odd), log);
  ASSERT_FALSE(spec2);
  EXPECT_NE(spec2.error().message.find("OpenAI-compatible"), std::string::npos);
}

TEST(ExpandPromptWithLlm, AnUnreachableServerSaysWhatToDo) {
  int port = 0;
  {
    FakeHttpServer closed([](const FakeHttpRequest&) { return FakeHttpResponse{}; });
    port = std::stoi(closed.Url("").substr(std::string("http://127.0.0.1:").size()));
  }
  LlmOptions options;
  options.url = "http://127.0.0.1:" + std::to_string(port) + "/v1/chat/completions";
  options.timeout_s = 5;
  RecordingLog log;
  auto spec = ExpandPromptWithLlm("a horse", options, log);
  ASSERT_FALSE(spec);
  EXPECT_EQ(spec.error().code, ErrorCode::kNetwork);
  EXPECT_NE(spec.error().message.find("--prompt.backend=rules"), std::string::npos);
}

}  // namespace
}  // namespace swan
