#include "core/pipeline/project.h"

#include <gtest/gtest.h>

#include "core/common/atomic_file.h"
#include "core/pipeline/standard_stages.h"
#include "tests/core/pipeline/test_stages.h"
#include "tests/support/temp_dir.h"

namespace swan::pipeline {
namespace {

bool Mentions(const Error& e, std::string_view text) {
  return e.message.find(text) != std::string::npos;
}

struct Fixture {
  swan::testing::TempDir dir;
  testing::RunCounts counts;
  StageRegistry registry = testing::ChainRegistry(counts);

  Expected<Project> OpenWith(const std::string& text) {
    EXPECT_TRUE(WriteFileAtomic(dir / "project.json", std::string_view(text)));
    return Project::Open(registry, dir.Path());
  }
};

TEST(Project, CreateSaveAndOpenRoundTripsEverySetting) {
  Fixture f;
  ProjectSettings settings;
  settings.prompt = "A horse galloping";
  settings.seed = 1234567;
  settings.drones = 2000;
  auto created = Project::Create(f.registry, f.dir.Path(), settings);
  ASSERT_TRUE(created) << created.error().message;
  ASSERT_TRUE(created->Set("b.gain", 4.5));
  ASSERT_TRUE(created->SetFromText("c.size-bytes", "64"));
  ASSERT_TRUE(created->Save());

  auto opened = Project::Open(f.registry, f.dir.Path());
  ASSERT_TRUE(opened) << opened.error().message;
  EXPECT_EQ(opened->Settings().prompt, "A horse galloping");
  EXPECT_EQ(opened->Settings().seed, 1234567);
  EXPECT_EQ(opened->Settings().drones, 2000);
  EXPECT_EQ(opened->Stage("b").params["gain"], 4.5);
  EXPECT_EQ(opened->Stage("c").params["size_bytes"], 64);
  EXPECT_EQ(opened->Stage("a").backend, "test");
  EXPECT_EQ(opened->ToJson(), created->ToJson());
}

TEST(Project, CreateRefusesToOverwriteAnExistingProject) {
  Fixture f;
  ASSERT_TRUE(Project::Create(f.registry, f.dir.Path(), {}));
  auto again = Project::Create(f.registry, f.dir.Path(), {});
  ASSERT_FALSE(again);
  EXPECT_TRUE(Mentions(again.error(), "already exists"));
}

TEST(Project, MissingKeysTakeDefaults) {
  Fixture f;
  auto p = f.OpenWith(R"({"format": "swan-project", "version": 1, "stages": {"b": {}}})");
  ASSERT_TRUE(p) << p.error().message;
  EXPECT_EQ(p->Settings().drones, ProjectSettings{}.drones);
  EXPECT_EQ(p->Stage("b").params["gain"], 1.0);
}

TEST(Project, AnOutOfRangeValueNamesTheFileTheFieldAndTheRange) {
  Fixture f;
  auto p = f.OpenWith(
      R"({"format": "swan-project", "version": 1, "stages": {"b": {"params": {"gain": 1000}}}})");
  ASSERT_FALSE(p);
  EXPECT_EQ(p.error().code, ErrorCode::kInvalidParams);
  EXPECT_TRUE(Mentions(p.error(), "project.json")) << p.error().message;
  EXPECT_TRUE(Mentions(p.error(), "stages.b.params.gain")) << p.error().message;
  EXPECT_TRUE(Mentions(p.error(), "[-100, 100]")) << p.error().message;
}

TEST(Project, AWrongTypeUnknownKeyOrUnknownStageIsRejected) {
  Fixture f;
  auto wrong_type =
      f.OpenWith(R"({"format": "swan-project", "version": 1, "project": {"drones": "many"}})");
  ASSERT_FALSE(wrong_type);
  EXPECT_TRUE(Mentions(wrong_type.error(), "project.drones")) << wrong_type.error().message;

  auto unknown_key = f.OpenWith(
      R"({"format": "swan-project", "version": 1, "stages": {"a": {"params": {"gian": 2}}}})");
  ASSERT_FALSE(unknown_key);
  EXPECT_TRUE(Mentions(unknown_key.error(), "did you mean 'gain'")) << unknown_key.error().message;

  auto unknown_stage =
      f.OpenWith(R"({"format": "swan-project", "version": 1, "stages": {"z": {}}})");
  ASSERT_FALSE(unknown_stage);
  EXPECT_TRUE(Mentions(unknown_stage.error(), "unknown stage 'z'"))
      << unknown_stage.error().message;

  auto unknown_top = f.OpenWith(R"({"format": "swan-project", "version": 1, "extra": 1})");
  ASSERT_FALSE(unknown_top);
  EXPECT_TRUE(Mentions(unknown_top.error(), "unknown key 'extra'"));
}

TEST(Project, CorruptJsonIsAClearErrorAndTheFileIsLeftAsItWas) {
  Fixture f;
  const std::string broken = R"({"format": "swan-project", "version": 1, )";
  auto p = f.OpenWith(broken);
  ASSERT_FALSE(p);
  EXPECT_TRUE(Mentions(p.error(), "not valid JSON"));
  EXPECT_EQ(*ReadFileToString(f.dir / "project.json"), broken);
}

TEST(Project, AFolderWithoutAProjectSaysHowToCreateOne) {
  Fixture f;
  auto p = Project::Open(f.registry, f.dir.Path());
  ASSERT_FALSE(p);
  EXPECT_EQ(p.error().code, ErrorCode::kNotFound);
  EXPECT_TRUE(Mentions(p.error(), "swan project init"));
}

TEST(Project, ASetThatFailsValidationChangesNothing) {
  Fixture f;
  Project p = Project::Defaults(f.registry, f.dir.Path());
  const auto before = p.ToJson();
  auto bad = p.SetFromText("b.gain", "1e9");
  ASSERT_FALSE(bad);
  EXPECT_TRUE(Mentions(bad.error(), "b.gain"));
  EXPECT_FALSE(p.Set("project.drones", 0));
  EXPECT_FALSE(p.Set("nosuchstage.gain", 1.0));
  EXPECT_FALSE(p.Set("a.backend", "gpu"));
  EXPECT_EQ(p.ToJson(), before);
}

TEST(StandardStages, RegistersTheNineStagesInPipelineOrder) {
  const StageRegistry registry = StandardStages();
  EXPECT_EQ(registry.NameList(),
            "prompt, video, segment, track, plan, safety, simulate, report, export");
  for (const auto& stage : registry.Stages()) {
    EXPECT_FALSE(stage.title.empty()) << stage.name;
    for (const auto& input : stage.inputs) {
      EXPECT_LT(registry.IndexOf(input), registry.IndexOf(stage.name)) << stage.name;
    }
  }
}

}  // namespace
}  // namespace swan::pipeline
