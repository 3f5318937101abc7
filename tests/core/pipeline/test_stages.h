// Stages defined by the tests to exercise the runner: a -> b -> c, each copying its input and
// appending its own parameter, counting how often it ran.
#pragma once

#include <atomic>
#include <csignal>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "core/common/atomic_file.h"
#include "core/pipeline/stage.h"

namespace swan::pipeline::testing {

struct ChainParams {
  double gain = 1.0;
  int size_bytes = 16;
  bool kill_mid_write = false;  // raise SIGKILL half-way through writing (crash test)
  bool fail = false;            // return an error instead of an artifact
};

inline const ParamTable<ChainParams>& ChainParamTable(const std::string& group) {
  static std::map<std::string, ParamTable<ChainParams>> tables;
  auto it = tables.find(group);
  if (it == tables.end()) {
    it = tables
             .emplace(group, ParamTable<ChainParams>(group)
                                 .Double("gain", &ChainParams::gain, "", -100.0, 100.0, "a gain")
                                 .Int("size_bytes", &ChainParams::size_bytes, "B", 1, 1 << 26,
                                      "payload size")
                                 .Bool("kill_mid_write", &ChainParams::kill_mid_write, "crash")
                                 .Bool("fail", &ChainParams::fail, "fail"))
             .first;
  }
  return it->second;
}

struct RunCounts {
  std::map<std::string, int> runs;
};

inline StageDefinition ChainStage(const std::string& name, std::vector<std::string> inputs,
                                  RunCounts& counts) {
  StageDefinition stage;
  stage.name = name;
  stage.title = "Test stage " + name;
  stage.doc = "copies its input and appends gain";
  stage.inputs = inputs;
  stage.params = ChainParamTable(name).Schema();
  StageBackend backend;
  backend.name = "test";
  backend.doc = "test backend";
  backend.run = [name, &counts](const StageContext& ctx) -> Expected<StageOutcome> {
    ++counts.runs[name];
    auto params = ChainParamTable(name).FromJson(ctx.params);
    if (!params) return tl::unexpected<Error>(params.error());
    if (params->fail) return MakeError(ErrorCode::kInfeasible, "asked to fail");
    std::string upstream;
    for (const auto& input : ctx.inputs) {
      auto text = ReadFileToString(input.dir / "out.txt");
      if (!text) return tl::unexpected<Error>(text.error());
      upstream += *text;
    }
    std::ostringstream content;
    content << upstream << name << ":" << params->gain << ":" << ctx.project.seed << "\n";
    ctx.progress.Report(0.5, "halfway");
    {
      std::ofstream out(ctx.output_dir / "out.txt", std::ios::binary);
      out << content.str();
      std::ofstream payload(ctx.output_dir / "payload.bin", std::ios::binary);
      const std::string half(static_cast<std::size_t>(params->size_bytes / 2), 'p');
      payload << half;
      payload.flush();
      if (params->kill_mid_write) std::raise(SIGKILL);
      payload << half;
    }
    ctx.progress.Report(1.0, "done");
    StageOutcome outcome;
    outcome.diagnostics.push_back(
        Diagnostic{Severity::kInfo, name + ".ran", std::nullopt, std::nullopt, "ran"});
    return outcome;
  };
  stage.backends.push_back(std::move(backend));
  return stage;
}

// a -> b -> c, plus d with no backend at the end.
inline StageRegistry ChainRegistry(RunCounts& counts, bool with_unavailable_tail = false) {
  StageRegistry registry;
  EXPECT_TRUE(registry.Add(ChainStage("a", {}, counts)));
  EXPECT_TRUE(registry.Add(ChainStage("b", {"a"}, counts)));
  EXPECT_TRUE(registry.Add(ChainStage("c", {"b"}, counts)));
  if (with_unavailable_tail) {
    StageDefinition d;
    d.name = "d";
    d.title = "Not yet built";
    d.inputs = {"c"};
    EXPECT_TRUE(registry.Add(std::move(d)));
  }
  return registry;
}

}  // namespace swan::pipeline::testing
