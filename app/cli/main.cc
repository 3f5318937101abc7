// swan: the command-line peer of SWAN Studio. Parses flags and dispatches to commands.cc.
#include <CLI/CLI.hpp>

#include "app/cli/bench_command.h"
#include "app/cli/command_set.h"
#include "app/cli/commands.h"
#include "app/cli/render_command.h"
#include "app/wiring/registry.h"

int main(int argc, char** argv) {
  using swan::cli::GlobalOptions;
  const swan::pipeline::StageRegistry registry = swan::app::BuildRegistry();

  CLI::App app{"SWAN Studio: a text prompt to a safe drone light show that real quadcopters fly"};
  app.require_subcommand(1);
  GlobalOptions global;
  // Global flags are accepted before or after the subcommand.
  auto add_global_flags = [&global](CLI::App* cmd) {
    cmd->add_flag("--json", global.json, "Machine-readable JSON on stdout");
    cmd->add_flag("-q,--quiet", global.quiet, "Only warnings and errors");
  };
  add_global_flags(&app);
  const std::string default_project = "out/default";

  swan::cli::RunOptions run;
  run.project_dir = default_project;
  auto* run_cmd = app.add_subcommand(
      "run",
      "Run the pipeline (creates the project with the embedded default prompt if needed). "
      "Parameter flags --<group>.<name>=<value> are saved into project.json first.");
  add_global_flags(run_cmd);
  run_cmd->add_option("-p,--project", run.project_dir, "Project folder")->capture_default_str();
  run_cmd->add_option("--prompt", run.prompt, "Set the project's prompt");
  run_cmd->add_option("--video", run.video_file,
                      "Import this video file as the reference video (sets video.backend=import)");
  run_cmd->add_option("--clip", run.clip,
                      "Film this named studio clip (`swan studio list`): sets its subject, motion, "
                      "set and, unless --prompt is given, its prompt");
  run_cmd->add_option("--from", run.from, "Recompute from this stage on (earlier ones from cache)");
  run_cmd->add_option("--to,--until", run.to, "Stop after this stage");
  run_cmd->add_flag("--force", run.force, "Recompute every stage in the range");
  run_cmd->allow_extras();

  swan::cli::RunOptions stage;
  stage.project_dir = default_project;
  std::string stage_name;
  auto* stage_cmd = app.add_subcommand(
      "stage", "Run one stage (its inputs must be cached); same parameter flags as run");
  add_global_flags(stage_cmd);
  stage_cmd->add_option("name", stage_name, "Stage name (see `swan params`)")->required();
  stage_cmd->add_option("-p,--project", stage.project_dir, "Project folder")->capture_default_str();
  stage_cmd->add_option("--prompt", stage.prompt, "Set the project's prompt");
  std::string stage_backend;
  stage_cmd->add_option("--backend", stage_backend, "Use this backend for the stage (saved)");
  stage_cmd->allow_extras();

  std::string params_group;
  auto* params_cmd = app.add_subcommand(
      "params", "List every parameter with its default, unit, allowed range and doc");
  add_global_flags(params_cmd);
  params_cmd->add_option("group", params_group, "Only this group (project or a stage name)");

  auto* project_cmd = app.add_subcommand("project", "Create or inspect a project folder");
  project_cmd->require_subcommand(1);
  swan::cli::InitOptions init;
  auto* init_cmd = project_cmd->add_subcommand("init", "Create a new project folder");
  add_global_flags(init_cmd);
  init_cmd->add_option("dir", init.project_dir, "Project folder")->required();
  init_cmd->add_option("--prompt", init.prompt, "The show's prompt");
  init_cmd->allow_extras();
  std::filesystem::path show_dir = default_project;
  auto* show_cmd = project_cmd->add_subcommand("show", "Show settings and cache status");
  add_global_flags(show_cmd);
  show_cmd->add_option("dir", show_dir, "Project folder")->capture_default_str();

  swan::cli::RenderOptions render;
  auto* render_cmd = app.add_subcommand(
      "render", "Render a preview image or video of a planned (plan) or flyable (safety) show");
  add_global_flags(render_cmd);
  render_cmd->add_option("dir", render.input, "Project folder, or a show artifact with show.json")
      ->required();
  render_cmd->add_option("-t,--time", render.time_s, "Show time in seconds (default: the middle)");
  render_cmd->add_option("-c,--camera", render.camera, "audience, top or orbit")
      ->capture_default_str();
  render_cmd->add_option("-s,--size", render.size, "Image size WIDTHxHEIGHT in pixels")
      ->capture_default_str();
  render_cmd->add_option("-o,--output", render.image, "Write one frame to this image (.png)");
  render_cmd->add_option("--video", render.video, "Write the whole show as a video (.mp4, H.264)");
  render_cmd->add_option("--fps", render.fps, "Frame rate of --video")->capture_default_str();
  render_cmd->add_flag("--beside-source", render.beside_source,
                       "Put the source video beside the show, frame-synchronised");
  render_cmd->add_option("--source", render.source,
                         "Video artifact folder for --beside-source (default: the project's)");
  render_cmd
      ->add_option("--style", render.style,
                   "lit (LEDs as seen at night), lit-and-dark, allocation (every drone, "
                   "tinted by role)")
      ->capture_default_str();
  render_cmd->add_option("--trails", render.trail_s, "Trail length in seconds (0: none)")
      ->capture_default_str();
  render_cmd
      ->add_option("--orbit-angle", render.orbit_deg,
                   "Azimuth of the orbit camera in degrees (a video turns once from here)")
      ->capture_default_str();
  render_cmd->add_flag("--no-volume", render.hide_volume, "Do not draw the flight volume box");

  auto* bench_cmd = app.add_subcommand("bench", "Measure headline performance figures");
  add_global_flags(bench_cmd);
  bench_cmd->require_subcommand(1);
  swan::cli::BenchRenderOptions bench_render;
  auto* bench_render_cmd = bench_cmd->add_subcommand(
      "render",
      "Milliseconds per preview frame of a synthetic show (target: 10 ms for 2000 "
      "drones at 1280x720 on llvmpipe)");
  add_global_flags(bench_render_cmd);
  bench_render_cmd->add_option("--drones", bench_render.drones, "Number of drones")
      ->capture_default_str();
  bench_render_cmd->add_option("-s,--size", bench_render.size, "Image size WIDTHxHEIGHT")
      ->capture_default_str();
  bench_render_cmd->add_option("--frames", bench_render.frames, "Measured frames")
      ->capture_default_str();
  bench_render_cmd->add_option("--warmup", bench_render.warmup_frames, "Unmeasured frames first")
      ->capture_default_str();
  bench_render_cmd->add_option("-c,--camera", bench_render.camera, "audience, top or orbit")
      ->capture_default_str();

  auto* eval_cmd =
      app.add_subcommand("eval", "Measure a stage's quality against studio ground truth");
  add_global_flags(eval_cmd);
  eval_cmd->require_subcommand(1);
  swan::cli::CommandSet commands;
  commands.root = &app;
  commands.eval = eval_cmd;
  commands.bench = bench_cmd;
  commands.global = &global;
  commands.registry = &registry;
  commands.add_global_flags = add_global_flags;
  swan::cli::AddSegmentCommands(commands);
  swan::cli::AddTrackCommands(commands);
  swan::cli::AddPlanCommands(commands);
  swan::cli::AddShowCommands(commands);
  swan::cli::AddSafetyCommands(commands);
  swan::cli::AddSimulateCommands(commands);
  swan::cli::AddExportCommands(commands);
  swan::cli::AddStudioCommands(commands);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return swan::cli::ReportError(global,
                                  swan::Error{swan::ErrorCode::kInvalidArgument,
                                              std::string(e.what()) + " (see `swan --help`)"});
  }

  auto overrides_of = [&](CLI::App* cmd) { return swan::cli::ParseOverrides(cmd->remaining()); };
  if (run_cmd->parsed()) {
    auto overrides = overrides_of(run_cmd);
    if (!overrides) return swan::cli::ReportError(global, overrides.error());
    run.overrides = *overrides;
    return swan::cli::RunPipelineCommand(registry, global, run);
  }
  if (stage_cmd->parsed()) {
    auto overrides = overrides_of(stage_cmd);
    if (!overrides) return swan::cli::ReportError(global, overrides.error());
    stage.overrides = *overrides;
    if (!stage_backend.empty()) {
      stage.overrides.insert(stage.overrides.begin(), {stage_name + ".backend", stage_backend});
    }
    stage.from = stage_name;
    stage.to = stage_name;
    return swan::cli::RunPipelineCommand(registry, global, stage);
  }
  if (render_cmd->parsed()) return swan::cli::RenderCommand(registry, global, render);
  if (bench_render_cmd->parsed()) return swan::cli::BenchRenderCommand(global, bench_render);
  if (params_cmd->parsed()) return swan::cli::ParamsCommand(registry, global, params_group);
  if (init_cmd->parsed()) {
    auto overrides = overrides_of(init_cmd);
    if (!overrides) return swan::cli::ReportError(global, overrides.error());
    init.overrides = *overrides;
    return swan::cli::ProjectInitCommand(registry, global, init);
  }
  if (show_cmd->parsed()) return swan::cli::ProjectShowCommand(registry, global, show_dir);
  for (const auto& [cmd, handler] : commands.handlers) {
    if (cmd->parsed()) return handler();
  }
  return 0;
}
