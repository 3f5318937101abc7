#include "core/pipeline/pipeline.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>

#include "core/common/atomic_file.h"
#include "core/common/hash.h"
#include "core/pipeline/artifact_store.h"
#include "tests/core/pipeline/test_stages.h"
#include "tests/support/temp_dir.h"

namespace swan::pipeline {
namespace {

namespace fs = std::filesystem;
using testing::ChainRegistry;
using testing::RunCounts;

class RecordingObserver : public PipelineObserver {
 public:
  void OnStageStarted(const StageDefinition& stage, int, int) override {
    started.push_back(stage.name);
  }
  void OnProgress(const StageDefinition&, double fraction, std::string_view) override {
    fractions.push_back(fraction);
  }
  void OnLog(LogLevel level, std::string_view message) override {
    if (level >= LogLevel::kWarning) warnings.emplace_back(message);
  }
  std::vector<std::string> started;
  std::vector<double> fractions;
  std::vector<std::string> warnings;
};

StageStatus StatusOf(const RunSummary& s, const std::string& stage) {
  for (const auto& r : s.stages) {
    if (r.stage == stage) return r.status;
  }
  ADD_FAILURE() << "no report for " << stage;
  return StageStatus::kUnavailable;
}

struct Fixture {
  swan::testing::TempDir dir;
  RunCounts counts;
  StageRegistry registry = ChainRegistry(counts);
  Project project = Project::Defaults(registry, dir.Path());

  RunSummary Run(const RunRequest& request = {}) {
    RecordingObserver observer;
    auto summary = RunPipeline(registry, project, request, observer);
    EXPECT_TRUE(summary) << (summary ? "" : summary.error().message);
    return summary ? *summary : RunSummary{};
  }
};

TEST(RunPipeline, ASecondRunWithUnchangedSettingsIsAllCacheHits) {
  Fixture f;
  const RunSummary first = f.Run();
  ASSERT_EQ(first.stages.size(), 3u);
  for (const auto& r : first.stages) EXPECT_EQ(r.status, StageStatus::kComputed) << r.stage;
  const RunSummary second = f.Run();
  for (const auto& r : second.stages) EXPECT_EQ(r.status, StageStatus::kCacheHit) << r.stage;
  EXPECT_EQ(f.counts.runs["a"], 1);
  EXPECT_EQ(f.counts.runs["c"], 1);
  // A cache hit replays the diagnostics of the original computation.
  ASSERT_EQ(second.stages[2].diagnostics.size(), 1u);
  EXPECT_EQ(second.stages[2].diagnostics[0].code, "c.ran");
}

TEST(RunPipeline, ChangingADownstreamParameterRerunsOnlyThatStageAndWhatFollows) {
  Fixture f;
  f.Run();
  ASSERT_TRUE(f.project.Set("b.gain", 2.5));
  const RunSummary s = f.Run();
  EXPECT_EQ(StatusOf(s, "a"), StageStatus::kCacheHit);
  EXPECT_EQ(StatusOf(s, "b"), StageStatus::kComputed);
  EXPECT_EQ(StatusOf(s, "c"), StageStatus::kComputed);
  EXPECT_EQ(f.counts.runs["a"], 1);
  EXPECT_EQ(f.counts.runs["b"], 2);
  auto text = ReadFileToString(s.stages[2].dir / "out.txt");
  ASSERT_TRUE(text);
  EXPECT_NE(text->find("b:2.5"), std::string::npos) << *text;

  ASSERT_TRUE(f.project.Set("c.gain", -1.0));
  const RunSummary t = f.Run();
  EXPECT_EQ(StatusOf(t, "a"), StageStatus::kCacheHit);
  EXPECT_EQ(StatusOf(t, "b"), StageStatus::kCacheHit);
  EXPECT_EQ(StatusOf(t, "c"), StageStatus::kComputed);
}

TEST(RunPipeline, ReturningToEarlierSettingsReusesTheirArtifacts) {
  Fixture f;
  f.Run();
  ASSERT_TRUE(f.project.Set("a.gain", 3.0));
  f.Run();
  ASSERT_TRUE(f.project.Set("a.gain", 1.0));
  const RunSummary s = f.Run();
  for (const auto& r : s.stages) EXPECT_EQ(r.status, StageStatus::kCacheHit) << r.stage;
  EXPECT_EQ(f.counts.runs["a"], 2);
}

TEST(RunPipeline, AProjectSettingInvalidatesEveryStage) {
  Fixture f;
  f.Run();
  ASSERT_TRUE(f.project.Set("project.seed", 99));
  const RunSummary s = f.Run();
  for (const auto& r : s.stages) EXPECT_EQ(r.status, StageStatus::kComputed) << r.stage;
}

TEST(RunPipeline, ToStopsAfterTheNamedStage) {
  Fixture f;
  const RunSummary s = f.Run({.from = "", .to = "b", .force = false});
  ASSERT_EQ(s.stages.size(), 2u);
  EXPECT_EQ(f.counts.runs["c"], 0);
}

TEST(RunPipeline, FromRecomputesTheStageAndLaterOnesButNeverEarlierOnes) {
  Fixture f;
  f.Run();
  const RunSummary s = f.Run({.from = "b", .to = "", .force = false});
  EXPECT_EQ(StatusOf(s, "a"), StageStatus::kCacheHit);
  EXPECT_EQ(StatusOf(s, "b"), StageStatus::kComputed);
  EXPECT_EQ(StatusOf(s, "c"), StageStatus::kComputed);
  EXPECT_EQ(f.counts.runs["a"], 1);
}

TEST(RunPipeline, FromWithAnUncachedUpstreamFailsAndSaysWhatToRun) {
  Fixture f;
  RecordingObserver observer;
  auto s = RunPipeline(f.registry, f.project, {.from = "c", .to = "c", .force = false}, observer);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, ErrorCode::kNotFound);
  EXPECT_NE(s.error().message.find("swan run --to a"), std::string::npos) << s.error().message;
  EXPECT_EQ(f.counts.runs["a"], 0);
}

TEST(RunPipeline, AnUnknownStageNameListsTheStages) {
  Fixture f;
  RecordingObserver observer;
  auto s = RunPipeline(f.registry, f.project, {.from = "", .to = "trak", .force = false}, observer);
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("a, b, c"), std::string::npos) << s.error().message;
}

TEST(RunPipeline, ForceRecomputesEverything) {
  Fixture f;
  f.Run();
  const RunSummary s = f.Run({.from = "", .to = "", .force = true});
  for (const auto& r : s.stages) EXPECT_EQ(r.status, StageStatus::kComputed);
  EXPECT_EQ(f.counts.runs["a"], 2);
}

TEST(RunPipeline, AFailingStageCommitsNothingAndNamesTheStage) {
  Fixture f;
  ASSERT_TRUE(f.project.Set("b.fail", true));
  RecordingObserver observer;
  auto s = RunPipeline(f.registry, f.project, {}, observer);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, ErrorCode::kInfeasible);
  EXPECT_NE(s.error().message.find("stage 'b'"), std::string::npos);
  int dirs = 0;
  for (const auto& e : fs::directory_iterator(f.project.CacheDir())) {
    EXPECT_EQ(e.path().filename().string().rfind("a-", 0), 0u) << e.path();
    ++dirs;
  }
  EXPECT_EQ(dirs, 1);
}

TEST(RunPipeline, CancellationStopsBeforeTheNextStageAndCommitsNothing) {
  Fixture f;
  CancelToken cancel;
  struct CancelAfterA : RecordingObserver {
    CancelToken token;
    void OnStageFinished(const StageReport& r) override {
      if (r.stage == "a") token.Cancel();
    }
  } observer;
  observer.token = cancel;
  auto s = RunPipeline(f.registry, f.project, {}, observer, cancel);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, ErrorCode::kCancelled);
  EXPECT_EQ(f.counts.runs["b"], 0);
}

TEST(RunPipeline, ProgressIsReportedWithinTheUnitInterval) {
  Fixture f;
  RecordingObserver observer;
  ASSERT_TRUE(RunPipeline(f.registry, f.project, {}, observer));
  ASSERT_FALSE(observer.fractions.empty());
  for (double x : observer.fractions) {
    EXPECT_GE(x, 0.0);
    EXPECT_LE(x, 1.0);
  }
  EXPECT_EQ(observer.started, (std::vector<std::string>{"a", "b", "c"}));
}

TEST(RunPipeline, StopsAtAStageWithoutABackendAndListsIt) {
  swan::testing::TempDir dir;
  RunCounts counts;
  const StageRegistry registry = ChainRegistry(counts, /*with_unavailable_tail=*/true);
  const Project project = Project::Defaults(registry, dir.Path());
  RecordingObserver observer;
  auto s = RunPipeline(registry, project, {}, observer);
  ASSERT_TRUE(s);
  EXPECT_FALSE(s->Complete());
  EXPECT_EQ(s->unavailable, (std::vector<std::string>{"d"}));
  EXPECT_EQ(StatusOf(*s, "d"), StageStatus::kUnavailable);
  auto only_d = RunPipeline(registry, project, {.from = "d", .to = "d", .force = false}, observer);
  ASSERT_FALSE(only_d);
  EXPECT_EQ(only_d.error().code, ErrorCode::kUnavailable);
}

TEST(RunPipeline, ACorruptArtifactIsDetectedAndRecomputedNeverTrusted) {
  Fixture f;
  const RunSummary first = f.Run();
  const fs::path b_out = first.stages[1].dir / "out.txt";
  {
    std::fstream file(b_out, std::ios::in | std::ios::out | std::ios::binary);
    file.seekp(0);
    file.put('X');  // same size, different content
  }
  const RunSummary second = f.Run();
  EXPECT_EQ(StatusOf(second, "a"), StageStatus::kCacheHit);
  EXPECT_EQ(StatusOf(second, "b"), StageStatus::kComputed);
  EXPECT_TRUE(second.stages[1].replaced_corrupt);
  EXPECT_EQ(f.counts.runs["b"], 2);
  auto text = ReadFileToString(b_out);
  ASSERT_TRUE(text);
  EXPECT_EQ(text->front(), 'a');
  // b recomputed to identical content, so c (keyed by content) is still a hit.
  EXPECT_EQ(StatusOf(second, "c"), StageStatus::kCacheHit);
}

TEST(ArtifactStore, AnArtifactOfManyFilesIsCommittedWithEveryFileInItsManifestAndVerifies) {
  // More files than are fsynced one by one (the planner's per-drone CSVs): the store flushes
  // them together, and the manifest still lists and checksums each.
  swan::testing::TempDir dir;
  const ArtifactStore store(dir / "cache");
  auto temp = store.BeginWrite("plan", "k1");
  ASSERT_TRUE(temp) << temp.error().message;
  constexpr int kFiles = 300;
  for (int i = 0; i < kFiles; ++i) {
    ASSERT_TRUE(WriteStagedFile(*temp / "csv" / ("drone_" + std::to_string(i) + ".csv"),
                                "t_s\n" + std::to_string(i) + "\n"));
  }
  auto manifest = store.Commit(*temp, "plan", "k1", "flow", {}, 0.5);
  ASSERT_TRUE(manifest) << manifest.error().message;
  EXPECT_EQ(manifest->files.size(), static_cast<std::size_t>(kFiles));
  EXPECT_EQ(manifest->files.front().path.rfind("csv/drone_", 0), 0u)
      << manifest->files.front().path;
  auto verified = store.Verify("plan", "k1");
  ASSERT_TRUE(verified) << verified.error().message;
  EXPECT_EQ(verified->content_hash, manifest->content_hash);
  // One changed byte in one of the many files is still caught.
  {
    std::fstream file(store.DirFor("plan", "k1") / "csv/drone_7.csv",
                      std::ios::in | std::ios::out | std::ios::binary);
    file.seekp(0);
    file.put('X');
  }
  EXPECT_FALSE(store.Verify("plan", "k1"));
}

TEST(RunPipeline, ATruncatedOrMissingManifestIsTreatedAsCorrupt) {
  Fixture f;
  const RunSummary first = f.Run();
  fs::resize_file(first.stages[0].dir / "payload.bin", 3);
  fs::remove(first.stages[2].dir / kManifestFileName);
  const RunSummary second = f.Run();
  EXPECT_EQ(StatusOf(second, "a"), StageStatus::kComputed);
  EXPECT_EQ(StatusOf(second, "c"), StageStatus::kComputed);
  EXPECT_TRUE(second.stages[2].replaced_corrupt);
}

TEST(RunPipeline, AProcessKilledMidWriteLeavesThePreviousArtifactIntactAndLoadable) {
  Fixture f;
  ASSERT_TRUE(f.project.Set("c.size_bytes", 1 << 20));
  const RunSummary before = f.Run();
  const StageReport previous_c = before.stages[2];

  // A changed parameter makes c write a new artifact; the child process dies half-way.
  ASSERT_TRUE(f.project.Set("c.gain", 7.0));
  ASSERT_TRUE(f.project.Set("c.kill_mid_write", true));
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    RecordingObserver observer;
    (void)RunPipeline(f.registry, f.project, {}, observer);
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the child should have been killed mid-write";

  const ArtifactStore store(f.project.CacheDir());
  auto intact = store.Verify("c", previous_c.key);
  ASSERT_TRUE(intact) << intact.error().message;
  EXPECT_EQ(intact->content_hash, previous_c.content_hash);
  auto text = ReadFileToString(previous_c.dir / "out.txt");
  ASSERT_TRUE(text);
  EXPECT_NE(text->find("c:1:"), std::string::npos);

  // The half-written artifact is not trusted: the next run computes it and cleans the remains.
  ASSERT_TRUE(f.project.Set("c.kill_mid_write", false));
  ASSERT_TRUE(f.project.Set("c.gain", 7.0));
  const RunSummary after = f.Run();
  EXPECT_EQ(StatusOf(after, "c"), StageStatus::kComputed);
  for (const auto& e : fs::directory_iterator(f.project.CacheDir())) {
    EXPECT_NE(e.path().filename().string().rfind(".tmp-", 0), 0u) << "left over: " << e.path();
  }
  EXPECT_EQ(fs::file_size(after.stages[2].dir / "payload.bin"), std::uintmax_t{1} << 20);
}

TEST(RunPipeline, ABackendFingerprintOfAnExternalFileJoinsTheCacheKey) {
  swan::testing::TempDir dir;
  RunCounts counts;
  StageRegistry registry;
  ASSERT_TRUE(registry.Add(testing::ChainStage("a", {}, counts)));
  StageBackend external = registry.Find("a")->backends.front();
  external.name = "external";
  external.fingerprint = [](const nlohmann::json&, const fs::path& project_dir) {
    return HashFile(project_dir / "input.txt");
  };
  ASSERT_TRUE(registry.AddBackend("a", external, /*make_default=*/true));
  EXPECT_EQ(registry.Find("a")->default_backend, "external");
  EXPECT_FALSE(registry.AddBackend("a", external, false)) << "duplicate backend names";
  EXPECT_FALSE(registry.AddBackend("zz", external, false)) << "unknown stage";
  const Project project = Project::Defaults(registry, dir.Path());
  RecordingObserver observer;

  auto missing = RunPipeline(registry, project, {}, observer);
  ASSERT_FALSE(missing) << "a fingerprint that cannot be computed fails the run";
  EXPECT_EQ(counts.runs["a"], 0);

  ASSERT_TRUE(WriteFileAtomic(dir / "input.txt", std::string_view("one")));
  ASSERT_TRUE(RunPipeline(registry, project, {}, observer));
  ASSERT_TRUE(RunPipeline(registry, project, {}, observer));
  EXPECT_EQ(counts.runs["a"], 1);
  ASSERT_TRUE(WriteFileAtomic(dir / "input.txt", std::string_view("two")));
  auto changed = RunPipeline(registry, project, {}, observer);
  ASSERT_TRUE(changed);
  EXPECT_EQ(changed->stages[0].status, StageStatus::kComputed);
  EXPECT_EQ(counts.runs["a"], 2);
}

// A stage after a -> b that asks for a smaller a.gain until it is at most `limit`, as the planner
// asks the tracker for fewer points.
StageDefinition RetryingStage(double limit, std::string target = "a") {
  StageDefinition stage;
  stage.name = "r";
  stage.title = "Retrying stage";
  stage.doc = "asks a to lower its gain";
  stage.inputs = {"b"};
  StageBackend backend;
  backend.name = "test";
  backend.run = [limit, target](const StageContext& ctx) -> Expected<StageOutcome> {
    auto text = ReadFileToString(ctx.Input("b").dir / "out.txt");
    if (!text) return tl::unexpected<Error>(text.error());
    const double gain = std::stod(text->substr(text->find("a:") + 2));
    StageOutcome outcome;
    if (gain > limit) {
      outcome.retry = UpstreamRetry{target, "gain", gain - 1.0, "the gain is too high"};
      return outcome;
    }
    std::ofstream(ctx.output_dir / "out.txt") << *text;
    return outcome;
  };
  stage.backends.push_back(std::move(backend));
  return stage;
}

TEST(RunPipeline, AStageCanAskForAnUpstreamStageToRunAgainWithAChangedParameter) {
  Fixture f;
  ASSERT_TRUE(f.registry.Add(RetryingStage(1.5)));
  f.project = Project::Defaults(f.registry, f.dir.Path());
  ASSERT_TRUE(f.project.Set("a.gain", 3.5));
  const RunSummary summary = f.Run();
  ASSERT_EQ(summary.adjustments.size(), 2u);
  EXPECT_EQ(summary.adjustments[1].stage, "a");
  EXPECT_DOUBLE_EQ(summary.adjustments[1].value.get<double>(), 1.5);
  ASSERT_EQ(summary.stages.size(), 4u);
  for (const auto& r : summary.stages) EXPECT_EQ(r.status, StageStatus::kComputed) << r.stage;
  auto text = ReadFileToString(summary.stages[3].dir / "out.txt");
  ASSERT_TRUE(text);
  EXPECT_NE(text->find("a:1.5"), std::string::npos) << *text;
  EXPECT_EQ(f.counts.runs["a"], 3);
  // The caller saves the adjustment; the next run is then all cache hits.
  ASSERT_TRUE(f.project.Set("a.gain", 1.5));
  const RunSummary again = f.Run();
  EXPECT_TRUE(again.adjustments.empty());
  for (const auto& r : again.stages) EXPECT_EQ(r.status, StageStatus::kCacheHit) << r.stage;
}

TEST(RunPipeline, RetriesAreBoundedAndThenTheRunFailsAsInfeasible) {
  Fixture f;
  ASSERT_TRUE(f.registry.Add(RetryingStage(-1000.0)));
  f.project = Project::Defaults(f.registry, f.dir.Path());
  RecordingObserver observer;
  RunRequest request;
  request.max_retries = 3;
  auto summary = RunPipeline(f.registry, f.project, request, observer);
  ASSERT_FALSE(summary);
  EXPECT_EQ(summary.error().code, ErrorCode::kInfeasible);
  EXPECT_NE(summary.error().message.find("the gain is too high"), std::string::npos);
  EXPECT_EQ(f.counts.runs["a"], 4);
}

TEST(RunPipeline, ARetryOfAStageThatIsNotAnInputIsABug) {
  Fixture f;
  ASSERT_TRUE(f.registry.Add(RetryingStage(0.0, "c")));
  f.project = Project::Defaults(f.registry, f.dir.Path());
  RecordingObserver observer;
  auto summary = RunPipeline(f.registry, f.project, {}, observer);
  ASSERT_FALSE(summary);
  EXPECT_EQ(summary.error().code, ErrorCode::kInternal);
}

// A stage after c that writes a file and reports an error diagnostic (a partial artifact).
StageDefinition PartialStage(bool errors_fail_run, int& runs) {
  StageDefinition stage;
  stage.name = "partial";
  stage.title = "Partial";
  stage.doc = "commits part of what was asked";
  stage.inputs = {"c"};
  stage.params = ParamTable<testing::ChainParams>("partial").Schema();
  stage.error_diagnostics_fail_run = errors_fail_run;
  StageBackend backend;
  backend.name = "test";
  backend.run = [&runs](const StageContext& ctx) -> Expected<StageOutcome> {
    ++runs;
    if (auto ok = WriteFileAtomic(ctx.output_dir / "kept.txt", "the part that passed"); !ok) {
      return tl::unexpected<Error>(ok.error());
    }
    StageOutcome outcome;
    outcome.diagnostics.push_back(Diagnostic{Severity::kError, "partial.failed", std::nullopt,
                                             std::nullopt, "format x failed: change y"});
    return outcome;
  };
  stage.backends.push_back(std::move(backend));
  stage.default_backend = "test";
  return stage;
}

TEST(RunPipeline, AStageWhoseErrorsFailTheRunCommitsItsArtifactAndFailsEveryRunOfIt) {
  Fixture f;
  int runs = 0;
  ASSERT_TRUE(f.registry.Add(PartialStage(true, runs)));
  f.project = Project::Defaults(f.registry, f.dir.Path());
  for (int attempt = 0; attempt < 2; ++attempt) {
    RecordingObserver observer;
    auto summary = RunPipeline(f.registry, f.project, {}, observer);
    ASSERT_FALSE(summary);
    EXPECT_EQ(summary.error().code, ErrorCode::kInfeasible);
    EXPECT_NE(summary.error().message.find("stage 'partial': format x failed: change y"),
              std::string::npos)
        << summary.error().message;
  }
  EXPECT_EQ(runs, 1);  // the second run failed from the cached artifact
  int committed = 0;
  for (const auto& e : fs::directory_iterator(f.project.CacheDir())) {
    if (e.path().filename().string().rfind("partial-", 0) == 0) {
      EXPECT_TRUE(fs::exists(e.path() / "kept.txt"));
      ++committed;
    }
  }
  EXPECT_EQ(committed, 1);
}

TEST(RunPipeline, ErrorDiagnosticsOfOtherStagesDoNotFailTheRun) {
  Fixture f;
  int runs = 0;
  ASSERT_TRUE(f.registry.Add(PartialStage(false, runs)));
  f.project = Project::Defaults(f.registry, f.dir.Path());
  const RunSummary s = f.Run();
  EXPECT_EQ(StatusOf(s, "partial"), StageStatus::kComputed);
}

TEST(StageRegistry, RejectsDuplicatesAndInputsThatAreNotRegisteredEarlier) {
  RunCounts counts;
  StageRegistry registry;
  ASSERT_TRUE(registry.Add(testing::ChainStage("a", {}, counts)));
  EXPECT_FALSE(registry.Add(testing::ChainStage("a", {}, counts)));
  auto late = registry.Add(testing::ChainStage("b", {"z"}, counts));
  ASSERT_FALSE(late);
  EXPECT_NE(late.error().message.find("'z'"), std::string::npos);
}

}  // namespace
}  // namespace swan::pipeline
