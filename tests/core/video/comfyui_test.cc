#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/common/atomic_file.h"
#include "core/media/video_writer.h"
#include "core/video/comfyui_video.h"
#include "core/video/comfyui_workflow.h"
#include "tests/support/fake_http_server.h"
#include "tests/support/temp_dir.h"

namespace swan::video {
namespace {

using swan::testing::FakeHttpRequest;
using swan::testing::FakeHttpResponse;
using swan::testing::FakeHttpServer;

constexpr int kWidth = 64;
constexpr int kHeight = 48;
constexpr int kFrames = 8;

PromptSpec Prompt() {
  PromptSpec p;
  p.original_prompt = "a horse";
  p.cinematic_enhancement = "Soft light";
  p.camera_angle_and_shot_type = "Full shot, side view";
  p.scene_description = "A horse standing, facing right";
  p.motion_description = "The horse gallops";
  p.segmentation_prompt = "a horse";
  return p;
}

// An MP4 like the one ComfyUI's SaveVideo writes, made with our own encoder.
std::string SmallMp4(const swan::testing::TempDir& dir) {
  media::VideoWriter writer;
  EXPECT_TRUE(writer.Open(dir / "fake.mp4", kWidth, kHeight, 16.0));
  for (int i = 0; i < kFrames; ++i) {
    EXPECT_TRUE(writer.Write(cv::Mat(kHeight, kWidth, CV_8UC3, cv::Scalar(20 * i, 100, 200))));
  }
  EXPECT_TRUE(writer.Close());
  return ReadFileToString(dir / "fake.mp4").value_or("");
}

std::string SmallPng() {
  std::vector<uchar> png;
  cv::imencode(".png", cv::Mat(kHeight, kWidth, CV_8UC3, cv::Scalar(1, 2, 3)), png);
  return std::string(png.begin(), png.end());
}

// A fake ComfyUI that runs the image workflow as p1 and the video workflow as p2.
struct FakeComfy {
  swan::testing::TempDir dir;
  std::string mp4 = SmallMp4(dir);
  std::string png = SmallPng();
  int queued = 0;
  int polls = 0;
  bool fail_execution = false;
  std::vector<nlohmann::json> graphs;
  FakeHttpServer server{[this](const FakeHttpRequest& r) { return Handle(r); }, 200};

  FakeHttpResponse Handle(const FakeHttpRequest& r) {
    if (r.method == "POST" && r.path == "/prompt") {
      const auto body = nlohmann::json::parse(r.body);
      graphs.push_back(body["prompt"]);
      for (const auto& [id, node] : body["prompt"].items()) {
        if (node["class_type"] == "UNETLoader" &&
            node["inputs"]["unet_name"] == "missing.safetensors") {
          return {400, nlohmann::json{{"error", {{"message", "Prompt outputs failed validation"}}},
                                      {"node_errors",
                                       {{id,
                                         {{"class_type", "UNETLoader"},
                                          {"errors",
                                           {{{"message", "Value not in list"},
                                             {"details", "unet_name: 'missing.safetensors'"}}}}}}}}}
                          .dump()};
        }
      }
      return {200, nlohmann::json{{"prompt_id", "p" + std::to_string(++queued)}}.dump()};
    }
    if (r.method == "GET" && r.path.starts_with("/history/")) {
      const std::string id = r.path.substr(9);
      if (++polls % 2 == 1) return {200, "{}"};  // still running
      if (fail_execution) {
        return {200, nlohmann::json{{id,
                                     {{"status",
                                       {{"status_str", "error"},
                                        {"messages",
                                         nlohmann::json::array({nlohmann::json::array(
                                             {"execution_error",
                                              {{"node_type", "KSamplerAdvanced"},
                                               {"exception_message", "CUDA out of memory"}}})})}}},
                                      {"outputs", nlohmann::json::object()}}}}
                            .dump()};
      }
      const bool image = id == "p1" && graphs.size() == 1 && graphs[0].contains("10") &&
                         graphs[0]["10"]["class_type"] == "SaveImage";
      const nlohmann::json file = {{"filename", image ? "swan_00001_.png" : "swan_00001_.mp4"},
                                   {"subfolder", ""},
                                   {"type", "output"}};
      return {200, nlohmann::json{{id, {{"status", {{"status_str", "success"}}},
                                        {"outputs", {{"99", {{"images", {file}}}}}}}}}
                       .dump()};
    }
    if (r.method == "GET" && r.path.starts_with("/view?filename=swan_00001_.png")) {
      return {200, png, "image/png"};
    }
    if (r.method == "GET" && r.path.starts_with("/view?filename=swan_00001_.mp4")) {
      return {200, mp4, "video/mp4"};
    }
    if (r.method == "POST" && r.path == "/upload/image") {
      return {200, R"({"name": "uploaded-start.png", "subfolder": "", "type": "input"})"};
    }
    if (r.method == "POST" && r.path == "/interrupt") return {200, "{}"};
    return {404, "not found"};
  }

  ComfyVideoRequest Request() const {
    ComfyVideoRequest request;
    request.server.url = server.Url("");
    request.server.poll_interval_s = 0.01;
    request.server.request_timeout_s = 10;
    request.seed = 77;
    return request;
  }
};

TEST(ComfyWorkflows, EveryShippedWorkflowLoadsAndMapsItsInputsToRealNodes) {
  for (const char* name : {"z_image_turbo_t2i", "wan22_i2v_fp8_4step", "wan22_t2v_fp8_4step"}) {
    auto workflow = LoadShippedComfyWorkflow(name);
    ASSERT_TRUE(workflow) << workflow.error().message;
    EXPECT_TRUE(workflow->Has("positive_prompt")) << name;
    EXPECT_TRUE(workflow->Has("seed")) << name;
  }
  auto i2v = LoadShippedComfyWorkflow("wan22_i2v_fp8_4step");
  ASSERT_TRUE(i2v);
  EXPECT_EQ(i2v->graph["12"]["inputs"]["length"], 81);
  EXPECT_EQ(i2v->graph["16"]["inputs"]["fps"], 16.0);
  ASSERT_TRUE(i2v->Set("seed", 5));
  EXPECT_EQ(i2v->graph["13"]["inputs"]["noise_seed"], 5);
  EXPECT_EQ(i2v->graph["14"]["inputs"]["noise_seed"], 5);
  auto unknown = LoadShippedComfyWorkflow("sdxl");
  ASSERT_FALSE(unknown);
  EXPECT_NE(unknown.error().message.find("wan22_i2v_fp8_4step"), std::string::npos);
}

TEST(GenerateComfyVideo, RunsTheStartFrameThenImageToVideoAndDecodesTheResult) {
  FakeComfy comfy;
  swan::testing::TempDir work;
  auto video = GenerateComfyVideo(Prompt(), comfy.Request(), work.Path(), Progress());
  ASSERT_TRUE(video) << video.error().message;
  EXPECT_EQ(video->FrameCount(), kFrames);
  EXPECT_EQ(video->Width(), kWidth);
  ASSERT_EQ(comfy.graphs.size(), 2u);
  EXPECT_EQ(comfy.graphs[0]["5"]["inputs"]["text"], Prompt().ImagePrompt());
  EXPECT_EQ(comfy.graphs[0]["8"]["inputs"]["seed"], 77);
  EXPECT_EQ(comfy.graphs[1]["9"]["inputs"]["text"], Prompt().VideoPrompt());
  EXPECT_EQ(comfy.graphs[1]["11"]["inputs"]["image"], "uploaded-start.png");
  EXPECT_TRUE(std::filesystem::exists(work / "start_frame.png"));
  EXPECT_TRUE(std::filesystem::exists(work / "video.mp4"));
}

TEST(GenerateComfyVideo, AMissingModelOnTheServerNamesTheNodeAndTheFile) {
  FakeComfy comfy;
  ComfyClient client(comfy.Request().server);
  auto workflow = LoadShippedComfyWorkflow("wan22_t2v_fp8_4step");
  ASSERT_TRUE(workflow);
  workflow->graph["1"]["inputs"]["unet_name"] = "missing.safetensors";
  auto id = client.Queue(workflow->graph);
  ASSERT_FALSE(id);
  EXPECT_EQ(id.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(id.error().message.find("UNETLoader"), std::string::npos) << id.error().message;
  EXPECT_NE(id.error().message.find("missing.safetensors"), std::string::npos);
}

TEST(GenerateComfyVideo, AnExecutionErrorOnTheServerIsReported) {
  FakeComfy comfy;
  comfy.fail_execution = true;
  swan::testing::TempDir work;
  ComfyVideoRequest request = comfy.Request();
  request.image_to_video = false;
  request.video_workflow = "wan22_t2v_fp8_4step";
  auto video = GenerateComfyVideo(Prompt(), request, work.Path(), Progress());
  ASSERT_FALSE(video);
  EXPECT_EQ(video.error().code, ErrorCode::kNetwork);
  EXPECT_NE(video.error().message.find("CUDA out of memory"), std::string::npos);
}

TEST(GenerateComfyVideo, CancellationInterruptsTheServer) {
  FakeComfy comfy;
  swan::testing::TempDir work;
  CancelToken cancel;
  cancel.Cancel();
  auto video = GenerateComfyVideo(Prompt(), comfy.Request(), work.Path(),
                                  Progress([](double, std::string_view) {}, cancel));
  ASSERT_FALSE(video);
  EXPECT_EQ(video.error().code, ErrorCode::kCancelled);
  bool interrupted = false;
  for (const auto& r : comfy.server.Requests()) interrupted |= r.path == "/interrupt";
  EXPECT_TRUE(interrupted);
}

TEST(GenerateComfyVideo, AnUnreachableServerSaysWhatToDo) {
  ComfyVideoRequest request;
  request.server.url = "http://127.0.0.1:9";
  swan::testing::TempDir work;
  auto video = GenerateComfyVideo(Prompt(), request, work.Path(), Progress());
  ASSERT_FALSE(video);
  EXPECT_EQ(video.error().code, ErrorCode::kNetwork);
  EXPECT_NE(video.error().message.find("--video.backend=studio"), std::string::npos);
}

}  // namespace
}  // namespace swan::video
