// Runs the real `swan` executable as a user would and checks its output and exit status.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "core/common/atomic_file.h"
#include "core/common/error.h"
#include "core/media/video_writer.h"
#include "tests/support/cli_runner.h"
#include "tests/support/fake_http_server.h"
#include "tests/support/temp_dir.h"

namespace swan {
namespace {

using Result = testing::CliResult;
using testing::Swan;

TEST(SwanCli, ParamsJsonListsTheProjectGroupAndEveryStageInOrder) {
  testing::TempDir dir;
  const Result r = Swan(dir, "params --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.is_array());
  std::vector<std::string> groups;
  for (const auto& g : j) groups.push_back(g["group"]);
  EXPECT_EQ(groups, (std::vector<std::string>{"project", "prompt", "video", "segment", "track",
                                              "plan", "safety", "simulate", "report", "export"}));
  bool found_seed = false;
  for (const auto& p : j[0]["params"]) {
    if (p["name"] == "project.seed") {
      found_seed = true;
      EXPECT_EQ(p["flag"], "--project.seed");
      EXPECT_EQ(p["default"], 1);
      EXPECT_FALSE(p["doc"].get<std::string>().empty());
    }
  }
  EXPECT_TRUE(found_seed);
}

TEST(SwanCli, ProjectInitWritesTheOverridesAndShowReadsThemBack) {
  testing::TempDir dir;
  const Result init = Swan(
      dir, "project init p --prompt 'A horse galloping' --project.seed=42 --project.drones 49");
  ASSERT_EQ(init.status, 0) << init.err;
  const Result show = Swan(dir, "--json project show p");
  ASSERT_EQ(show.status, 0) << show.err;
  const auto j = nlohmann::json::parse(show.out);
  EXPECT_EQ(j["project"]["prompt"], "A horse galloping");
  EXPECT_EQ(j["project"]["seed"], 42);
  EXPECT_EQ(j["project"]["drones"], 49);
  EXPECT_EQ(j["status"]["track"]["available"], true);
}

TEST(SwanCli, AnOutOfRangeFlagFailsWithTheInvalidParamsExitCodeAndWritesNothing) {
  testing::TempDir dir;
  const Result r = Swan(dir, "project init p --project.drones=0");
  EXPECT_EQ(r.status, ExitStatusFor(ErrorCode::kInvalidParams));
  EXPECT_NE(r.err.find("project.drones"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("[1, 10000]"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "p/project.json"));
}

TEST(SwanCli, AnUnknownParameterSuggestsTheNearestName) {
  testing::TempDir dir;
  const Result r = Swan(dir, "project init p --project.sed=3");
  EXPECT_EQ(r.status, ExitStatusFor(ErrorCode::kInvalidParams));
  EXPECT_NE(r.err.find("did you mean 'seed'"), std::string::npos) << r.err;
}

TEST(SwanCli, ACorruptProjectFileIsReportedWithItsPathAndLeftUntouched) {
  testing::TempDir dir;
  ASSERT_TRUE(WriteFileAtomic(dir / "p/project.json", std::string_view("{not json")));
  const Result r = Swan(dir, "run -p p");
  EXPECT_EQ(r.status, ExitStatusFor(ErrorCode::kInvalidParams));
  EXPECT_NE(r.err.find("p/project.json"), std::string::npos) << r.err;
  EXPECT_EQ(*ReadFileToString(dir / "p/project.json"), "{not json");
}

TEST(SwanCli, RunOnTheDefaultProjectGoesFromThePromptToExportedShowFiles) {
  testing::TempDir dir;
  // The embedded default prompt with a small studio clip and a small fleet, so the test stays
  // quick; every stage runs with its default backend. 24 frames (1.5 s) let the whale breach far
  // enough that half the fleet flies (15 of 30 drones, measured).
  const Result r = Swan(dir,
                        "--json run --video.frames=24 --video.width-px=320 --video.height-px=180 "
                        "--project.drones=30");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["complete"].get<bool>()) << r.out;
  const std::vector<std::string> order = {"prompt", "video",    "segment", "track", "plan",
                                          "safety", "simulate", "report",  "export"};
  ASSERT_EQ(j["stages"].size(), order.size()) << r.out;
  std::map<std::string, std::filesystem::path> dirs;
  for (std::size_t i = 0; i < order.size(); ++i) {
    EXPECT_EQ(j["stages"][i]["stage"], order[i]);
    EXPECT_EQ(j["stages"][i]["status"], "computed") << order[i];
    dirs[order[i]] = dir / j["stages"][i]["dir"].get<std::string>();
  }
  EXPECT_EQ(j["stages"][1]["backend"], "studio");
  EXPECT_TRUE(std::filesystem::exists(dirs["video"] / "frames/000023.png"));
  // A show, not a smoke test: a good part of the fleet flies, and the certificate passes.
  constexpr int kMinDronesFlying = 12;
  auto summary = ReadFileToString(dirs["plan"] / "plan_summary.json");
  ASSERT_TRUE(summary) << summary.error().message;
  EXPECT_GE(nlohmann::json::parse(*summary)["drones_used"].get<int>(), kMinDronesFlying)
      << *summary;
  auto certificate = ReadFileToString(dirs["safety"] / "safety_certificate.json");
  ASSERT_TRUE(certificate) << certificate.error().message;
  EXPECT_TRUE(nlohmann::json::parse(*certificate)["passed"].get<bool>()) << *certificate;
  EXPECT_TRUE(std::filesystem::exists(dirs["export"] / "crazyflie/safety_certificate.json"));
  EXPECT_TRUE(std::filesystem::exists(dirs["segment"] / "masks.json"));
  EXPECT_TRUE(std::filesystem::exists(dirs["track"] / "tracks.json"));
  EXPECT_TRUE(std::filesystem::exists(dirs["plan"] / "show.json"));
  EXPECT_TRUE(std::filesystem::exists(dirs["safety"] / "safety_certificate.json"));
  EXPECT_TRUE(std::filesystem::exists(dirs["report"] / "report.html"));
  EXPECT_TRUE(std::filesystem::exists(dirs["report"] / "metrics.json"));
  EXPECT_TRUE(std::filesystem::exists(dir / "out/default/project.json"));
}

const nlohmann::json* PromptArtifact(const nlohmann::json& j) {
  for (const auto& stage : j["stages"]) {
    if (stage["stage"] == "prompt" && stage.contains("artifact")) return &stage["artifact"];
  }
  return nullptr;
}

TEST(SwanCli, StagePromptPrintsTheFiveFieldsOfTheStructuredPrompt) {
  testing::TempDir dir;
  const Result r =
      Swan(dir, "stage prompt --prompt 'a white horse galloping across a field' --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto* artifact = PromptArtifact(j);
  ASSERT_NE(artifact, nullptr) << r.out;
  for (const char* field : {"cinematic_enhancement", "camera_angle_and_shot_type",
                            "scene_description", "motion_description", "segmentation_prompt"}) {
    EXPECT_FALSE((*artifact)[field].get<std::string>().empty()) << field;
  }
  EXPECT_EQ((*artifact)["segmentation_prompt"], "a white horse");
}

TEST(SwanCli, StagePromptWithTheLlmBackendUsesTheConfiguredServer) {
  testing::TempDir dir;
  nlohmann::json answer = {{"Cinematic Enhancement", "Soft overcast light"},
                           {"Camera Angle and Shot Type", "Full shot, side view"},
                           {"Scene Description", "A pony standing, facing right"},
                           {"Motion Description", "The pony trots to the right"},
                           {"Segmentation Prompt", "a pony"}};
  testing::FakeHttpServer server([&](const testing::FakeHttpRequest&) {
    return testing::FakeHttpResponse{
        200, nlohmann::json{{"choices", {{{"message", {{"content", answer.dump()}}}}}}}.dump()};
  });
  const Result r = Swan(dir,
                        "stage prompt --backend llm --prompt 'a pony trotting' "
                        "--prompt.llm-url=" +
                            server.Url("/v1/chat/completions") + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto* artifact = PromptArtifact(j);
  ASSERT_NE(artifact, nullptr) << r.out;
  EXPECT_EQ((*artifact)["segmentation_prompt"], "a pony");
  EXPECT_EQ(server.Requests().size(), 1u);
}

TEST(SwanCli, AnUnreachableLlmServerFailsWithTheNetworkExitCodeAndNoArtifact) {
  testing::TempDir dir;
  const Result r = Swan(dir,
                        "stage prompt --backend llm --prompt.llm-url=http://127.0.0.1:9/v1 "
                        "--prompt.llm-timeout-s=5");
  EXPECT_EQ(r.status, ExitStatusFor(ErrorCode::kNetwork)) << r.err;
  EXPECT_NE(r.err.find("not reachable"), std::string::npos) << r.err;
  for (const auto& e : std::filesystem::directory_iterator(dir / "out/default/cache")) {
    ADD_FAILURE() << "left an artifact: " << e.path();
  }
}

TEST(SwanCli, RunWithAVideoFileImportsItAsTheReferenceVideo) {
  testing::TempDir dir;
  media::VideoWriter writer;
  ASSERT_TRUE(writer.Open(dir / "clip.mp4", 64, 48, 16.0));
  for (int i = 0; i < 12; ++i)
    ASSERT_TRUE(writer.Write(cv::Mat(48, 64, CV_8UC3, cv::Scalar(i, 90, 200))));
  ASSERT_TRUE(writer.Close());
  const Result r =
      Swan(dir, "--json run --prompt 'a horse galloping' --video clip.mp4 --until video");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["stages"].size(), 2u);
  EXPECT_EQ(j["stages"][1]["stage"], "video");
  EXPECT_EQ(j["stages"][1]["backend"], "import");
  const std::filesystem::path artifact = j["stages"][1]["dir"].get<std::string>();
  EXPECT_TRUE(std::filesystem::exists(dir / artifact / "frames/000011.png"));

  // Replacing the file's content re-runs the stage even though its path is the same.
  std::filesystem::resize_file(dir / "clip.mp4", 100);
  const Result corrupt = Swan(dir, "run --until video");
  EXPECT_EQ(corrupt.status, ExitStatusFor(ErrorCode::kCorruptData)) << corrupt.err;
  EXPECT_NE(corrupt.err.find("clip.mp4"), std::string::npos) << corrupt.err;
}

TEST(SwanCli, AnUnknownStudioSubjectFailsWithTheAlternativesAndLeavesNoVideoArtifact) {
  testing::TempDir dir;
  const Result r = Swan(dir, "run --prompt 'A T-Rex roaring' --until video");
  EXPECT_EQ(r.status, ExitStatusFor(ErrorCode::kInvalidParams)) << r.err;
  EXPECT_NE(r.err.find("--video.backend=comfyui"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--video FILE"), std::string::npos) << r.err;
  for (const auto& e : std::filesystem::directory_iterator(dir / "out/default/cache")) {
    EXPECT_EQ(e.path().filename().string().rfind("prompt-", 0), 0u) << "left: " << e.path();
  }
}

TEST(SwanCli, RunWithANamedClipFilmsThatClipWithItsPrompt) {
  testing::TempDir dir;
  const Result r = Swan(dir, "run --clip boxer-cluttered --until prompt");
  ASSERT_EQ(r.status, 0) << r.err;
  auto text = ReadFileToString(dir / "out/default/project.json");
  ASSERT_TRUE(text) << text.error().message;
  const auto project = nlohmann::json::parse(*text);
  EXPECT_EQ(project["stages"]["video"]["backend"], "studio") << *text;
  const auto& video = project["stages"]["video"]["params"];
  EXPECT_EQ(video["studio_from_prompt"], false) << *text;
  EXPECT_EQ(video["subject"], "humanoid") << *text;
  EXPECT_EQ(video["mocap_file"], "Boxing_Toes.bvh") << *text;
  EXPECT_DOUBLE_EQ(video["mocap_start_s"].get<double>(), 3.0) << *text;
  EXPECT_EQ(video["background"], "cluttered") << *text;
  EXPECT_NE(project["project"]["prompt"].get<std::string>().find("boxer"), std::string::npos)
      << *text;

  // An explicit prompt wins over the clip's.
  const Result mine = Swan(dir, "run --clip dancer --prompt 'a red dancer' --until prompt");
  ASSERT_EQ(mine.status, 0) << mine.err;
  text = ReadFileToString(dir / "out/default/project.json");
  ASSERT_TRUE(text);
  EXPECT_EQ(nlohmann::json::parse(*text)["project"]["prompt"], "a red dancer");
}

TEST(SwanCli, TwoRunsOfTheSameProjectRenderBitIdenticalVideos) {
  // Separate processes, so uninitialised memory or address-dependent order cannot agree by luck.
  testing::TempDir dir;
  std::string hashes[2];
  for (int i = 0; i < 2; ++i) {
    const std::string project = "p" + std::to_string(i);
    const Result r = Swan(dir, "--json run -p " + project +
                                   " --video.frames=24 --video.width-px=320 --video.height-px=180"
                                   " --until video");
    ASSERT_EQ(r.status, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    auto manifest =
        ReadFileToString(dir / j["stages"][1]["dir"].get<std::string>() / "manifest.json");
    ASSERT_TRUE(manifest) << manifest.error().message;
    hashes[i] = nlohmann::json::parse(*manifest)["content_hash"].get<std::string>();
  }
  EXPECT_EQ(hashes[0], hashes[1]);
}

TEST(SwanCli, AnUnknownClipNamesTheValidOnesAndCreatesNothing) {
  testing::TempDir dir;
  const Result r = Swan(dir, "run --clip unicorn");
  EXPECT_EQ(r.status, ExitStatusFor(ErrorCode::kInvalidArgument)) << r.err;
  EXPECT_NE(r.err.find("unicorn"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("whale-breach"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "out/default/project.json"));
}

TEST(SwanCli, StageWithoutCachedInputsSaysWhatToRunFirst) {
  testing::TempDir dir;
  const Result r = Swan(dir, "stage track");
  EXPECT_EQ(r.status, ExitStatusFor(ErrorCode::kNotFound)) << r.err;
  EXPECT_NE(r.err.find("swan run --to"), std::string::npos) << r.err;
}

TEST(SwanCli, AMalformedCommandLineIsAUsageError) {
  testing::TempDir dir;
  EXPECT_EQ(Swan(dir, "frobnicate").status, ExitStatusFor(ErrorCode::kInvalidArgument));
  EXPECT_EQ(Swan(dir, "run stray").status, ExitStatusFor(ErrorCode::kInvalidArgument));
  EXPECT_EQ(Swan(dir, "params nosuchgroup").status, ExitStatusFor(ErrorCode::kNotFound));
}

}  // namespace
}  // namespace swan
