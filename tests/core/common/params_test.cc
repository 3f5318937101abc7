#include "core/common/params.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace swan {
namespace {

enum class Flow { kDis, kPyrLk };

struct TestParams {
  double repel_weight = 0.4;
  int horizon_frames = 2;
  bool check_collisions = true;
  std::string label = "default";
  Flow flow = Flow::kDis;

  Expected<void> Validate() const {
    if (horizon_frames == 3 && !check_collisions) {
      return MakeError(ErrorCode::kInvalidParams,
                       "horizon_frames = 3 needs check_collisions = true");
    }
    return {};
  }
};

const ParamTable<TestParams>& Table() {
  static const auto table =
      ParamTable<TestParams>("track")
          .Double("repel_weight", &TestParams::repel_weight, "", 0.0, 10.0, "w_repel")
          .Int("horizon_frames", &TestParams::horizon_frames, "frames", 2, 16, "h")
          .Bool("check_collisions", &TestParams::check_collisions, "inter-frame check")
          .String("label", &TestParams::label, "free text")
          .Enum("flow", &TestParams::flow, {{Flow::kDis, "dis"}, {Flow::kPyrLk, "pyrlk"}},
                "flow estimator");
  return table;
}

bool Mentions(const Error& e, std::string_view text) {
  return e.message.find(text) != std::string::npos;
}

TEST(ParamTable, DefaultsComeFromTheStructInitialisers) {
  const nlohmann::json d = Table().Schema().Defaults();
  EXPECT_EQ(d["repel_weight"], 0.4);
  EXPECT_EQ(d["horizon_frames"], 2);
  EXPECT_EQ(d["check_collisions"], true);
  EXPECT_EQ(d["label"], "default");
  EXPECT_EQ(d["flow"], "dis");
}

TEST(ParamTable, JsonRoundTripsEveryField) {
  TestParams p;
  p.repel_weight = 1.25;
  p.horizon_frames = 7;
  p.check_collisions = false;
  p.label = "a \"quoted\" label";
  p.flow = Flow::kPyrLk;
  const nlohmann::json j = Table().ToJson(p);
  auto back = Table().FromJson(nlohmann::json::parse(j.dump()));
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->repel_weight, 1.25);
  EXPECT_EQ(back->horizon_frames, 7);
  EXPECT_FALSE(back->check_collisions);
  EXPECT_EQ(back->label, p.label);
  EXPECT_EQ(back->flow, Flow::kPyrLk);
  EXPECT_EQ(Table().ToJson(*back), j);
}

TEST(ParamTable, MissingKeysTakeDefaultsAndKebabCaseIsAccepted) {
  auto p = Table().FromJson(nlohmann::json{{"repel-weight", 2.0}});
  ASSERT_TRUE(p);
  EXPECT_EQ(p->repel_weight, 2.0);
  EXPECT_EQ(p->horizon_frames, 2);
}

TEST(ParamTable, AnOutOfRangeValueNamesTheFieldAndTheAllowedRange) {
  auto p = Table().FromJson(nlohmann::json{{"repel_weight", 12.5}});
  ASSERT_FALSE(p);
  EXPECT_EQ(p.error().code, ErrorCode::kInvalidParams);
  EXPECT_TRUE(Mentions(p.error(), "track.repel_weight")) << p.error().message;
  EXPECT_TRUE(Mentions(p.error(), "12.5")) << p.error().message;
  EXPECT_TRUE(Mentions(p.error(), "[0, 10]")) << p.error().message;
}

TEST(ParamTable, AWrongTypeIsRejectedWithTheFieldName) {
  auto p = Table().FromJson(nlohmann::json{{"horizon_frames", "two"}});
  ASSERT_FALSE(p);
  EXPECT_TRUE(Mentions(p.error(), "track.horizon_frames")) << p.error().message;
  EXPECT_TRUE(Mentions(p.error(), "not a number")) << p.error().message;
  auto q = Table().FromJson(nlohmann::json{{"horizon_frames", 2.5}});
  ASSERT_FALSE(q);
  EXPECT_TRUE(Mentions(q.error(), "not an integer")) << q.error().message;
  auto r = Table().FromJson(nlohmann::json{{"check_collisions", 1}});
  ASSERT_FALSE(r);
  EXPECT_TRUE(Mentions(r.error(), "not a boolean")) << r.error().message;
}

TEST(ParamTable, NonFiniteNumbersAreRejected) {
  auto p =
      Table().FromJson(nlohmann::json{{"repel_weight", std::numeric_limits<double>::quiet_NaN()}});
  ASSERT_FALSE(p);
  EXPECT_TRUE(Mentions(p.error(), "track.repel_weight")) << p.error().message;
  auto text = Table().Schema().ParseText("repel-weight", "nan");
  ASSERT_FALSE(text);
  EXPECT_TRUE(Mentions(text.error(), "--track.repel-weight=nan")) << text.error().message;
  EXPECT_TRUE(Mentions(text.error(), "finite")) << text.error().message;
}

TEST(ParamTable, AnUnknownKeyIsAnErrorWithASuggestion) {
  auto p = Table().FromJson(nlohmann::json{{"repel_wieght", 1.0}});
  ASSERT_FALSE(p);
  EXPECT_TRUE(Mentions(p.error(), "unknown parameter 'repel_wieght'")) << p.error().message;
  EXPECT_TRUE(Mentions(p.error(), "did you mean 'repel_weight'")) << p.error().message;
}

TEST(ParamTable, AnUnknownEnumChoiceListsTheChoices) {
  auto p = Table().FromJson(nlohmann::json{{"flow", "raft"}});
  ASSERT_FALSE(p);
  EXPECT_TRUE(Mentions(p.error(), "one of: dis, pyrlk")) << p.error().message;
}

TEST(ParamTable, CrossFieldValidationRunsAfterTheSchema) {
  auto p = Table().FromJson(nlohmann::json{{"horizon_frames", 3}, {"check_collisions", false}});
  ASSERT_FALSE(p);
  EXPECT_TRUE(Mentions(p.error(), "needs check_collisions")) << p.error().message;
}

struct Outer {
  TestParams inner;
  double scale = 2.0;
};

TEST(ParamTable, IncludeNestsAnotherTableUnderAPrefix) {
  const auto outer = ParamTable<Outer>("video")
                         .Double("scale", &Outer::scale, "", 0.0, 5.0, "scale")
                         .Include(&Outer::inner, Table(), "inner_");
  ASSERT_NE(outer.Schema().Find("inner_repel_weight"), nullptr);
  EXPECT_EQ(outer.Schema().Defaults()["inner_flow"], "dis");
  auto p = outer.FromJson(nlohmann::json{{"inner_horizon_frames", 9}, {"scale", 1.5}});
  ASSERT_TRUE(p) << p.error().message;
  EXPECT_EQ(p->inner.horizon_frames, 9);
  EXPECT_EQ(p->scale, 1.5);
  EXPECT_EQ(outer.ToJson(*p)["inner_horizon_frames"], 9);
  auto bad = outer.FromJson(nlohmann::json{{"inner_repel_weight", 11.0}});
  ASSERT_FALSE(bad);
  EXPECT_TRUE(Mentions(bad.error(), "video.inner_repel_weight")) << bad.error().message;
}

TEST(ParamSchema, ParsesCommandLineTextByType) {
  const ParamSchema& s = Table().Schema();
  EXPECT_EQ(*s.ParseText("repel-weight", "0.4"), 0.4);
  EXPECT_EQ(*s.ParseText("horizon_frames", "4"), 4);
  EXPECT_EQ(*s.ParseText("check-collisions", "false"), false);
  EXPECT_EQ(*s.ParseText("flow", "pyrlk"), "pyrlk");
  EXPECT_FALSE(s.ParseText("horizon-frames", "4.5"));
  EXPECT_FALSE(s.ParseText("repel-weight", "0.4x"));
  EXPECT_FALSE(s.ParseText("no-such-param", "1"));
}

TEST(ParamSchema, DescribesUnitsRangesAndCliNames) {
  const ParamInfo* info = Table().Schema().Find("horizon-frames");
  ASSERT_NE(info, nullptr);
  EXPECT_EQ(info->CliName(), "horizon-frames");
  EXPECT_EQ(info->unit, "frames");
  EXPECT_EQ(info->AllowedText(), "an integer in [2, 16] frames");
  EXPECT_EQ(info->doc, "h");
}

}  // namespace
}  // namespace swan
