// marvel-render: renders scene visits of the simulated world into recorded sequences, and plans.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>
#include <vector>

#include "marvel/imageio/write.hpp"
#include "marvel/sim/world/plan.hpp"
#include "marvel/tools/render/plan_raster.hpp"
#include "marvel/tools/render/progress.hpp"
#include "marvel/tools/render/render_jobs.hpp"

namespace fs = std::filesystem;
namespace render = marvel::tools::render;
namespace world = marvel::sim::world;

namespace {

/// Options of the rendering subcommands (visit, room, tour).
struct RenderArgs {
  std::string mode = "turntable";
  std::uint64_t seed = 1;
  std::string rig = "thesis";
  std::string format = "png";
  bool no_truth = false;
  int jobs = 1;
  bool force = false;
};

void add_render_options(CLI::App& cmd, RenderArgs& args) {
  cmd.add_option("--mode", args.mode,
                 "turntable: 8 views at 45 deg; robot-turning: 18 views at 20 deg with odometry")
      ->check(CLI::IsMember({"turntable", "robot-turning"}))
      ->capture_default_str();
  cmd.add_option("--seed", args.seed,
                 "Run seed; each visit's seed is derived from (seed, room, visit)")
      ->capture_default_str();
  cmd.add_option("--rig", args.rig, "thesis: 288x227 (Section 2.3.2); vga: 640x480")
      ->check(CLI::IsMember({"thesis", "vga"}))
      ->capture_default_str();
  cmd.add_option("--format", args.format, "Image files: 8-bit grey png or binary pgm")
      ->check(CLI::IsMember({"png", "pgm"}))
      ->capture_default_str();
  cmd.add_flag("--no-truth", args.no_truth,
               "Skip the disparity and depth maps (true poses and angles are still written)");
  cmd.add_option("--jobs,-j", args.jobs, "Visits rendered in parallel threads")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  cmd.add_flag("--force", args.force, "Replace existing sequences in the output directories");
}

render::RenderSettings settings_of(const RenderArgs& args) {
  render::RenderSettings s;
  s.mode = args.mode == "robot-turning" ? world::AcquisitionMode::robot_turn
                                        : world::AcquisitionMode::turntable;
  s.seed = args.seed;
  s.rig = args.rig == "vga" ? render::RigChoice::vga : render::RigChoice::thesis;
  s.format = args.format == "pgm" ? marvel::sim::SequenceImageFormat::pgm
                                  : marvel::sim::SequenceImageFormat::png;
  s.truth = !args.no_truth;
  return s;
}

int fail(const render::ToolError& error) {
  std::fprintf(stderr, "marvel-render: error: %s\n", error.message.c_str());
  return error.exit_code;
}

std::string mebibytes(std::uintmax_t bytes) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.1f MiB", static_cast<double>(bytes) / (1024.0 * 1024.0));
  return buf;
}

/// Renders `jobs` with progress on stderr and a summary line on stdout.
int run(const std::vector<render::VisitJob>& jobs, const RenderArgs& args, const fs::path& out) {
  if (auto ok = render::prepare_targets(jobs, args.force); !ok) return fail(ok.error());
  const render::RenderSettings settings = settings_of(args);
  const int views = static_cast<int>(jobs.size()) * render::views_per_visit(settings.mode);
  const auto start = std::chrono::steady_clock::now();
  render::Progress progress(static_cast<int>(jobs.size()), views, stderr, ::isatty(2) == 1);
  const auto stats = render::run_jobs(jobs, settings, args.jobs, &progress);
  progress.finish();
  if (!stats) return fail(stats.error());
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("marvel-render: %d visit%s, %d views -> %s in %.1f s with %d job%s (%s)\n",
              stats->visits, stats->visits == 1 ? "" : "s", stats->views, out.string().c_str(),
              seconds, args.jobs, args.jobs == 1 ? "" : "s",
              mebibytes(render::directory_bytes(out)).c_str());
  return render::kExitOk;
}

int plan(const fs::path& scene_path, const fs::path& out, int visit) {
  auto scene = render::load_scene_file(scene_path);
  if (!scene) return fail(scene.error());
  const int visits = static_cast<int>((*scene)->visits.size());
  if (visit < 0 || visit > visits) {
    return fail({render::kExitInput, (*scene)->file + ": --visit " + std::to_string(visit) +
                                         " is out of range: 0 (base) or 1.." +
                                         std::to_string(visits)});
  }
  const std::string ext = out.extension().string();
  if (ext != ".svg" && ext != ".png") {
    return fail({render::kExitInput,
                 out.string() + ": --out must name a .svg or .png file (found '" + ext + "')"});
  }
  std::error_code ec;
  if (out.has_parent_path()) fs::create_directories(out.parent_path(), ec);
  if (ec) {
    return fail({render::kExitFailure,
                 out.parent_path().string() + ": cannot create directory: " + ec.message()});
  }
  world::PlanOptions options;
  options.visit = visit;
  if (ext == ".png") {
    const auto image = render::rasterise_plan(**scene, options);
    if (auto ok = marvel::imageio::write_png(out, image.view()); !ok) {
      return fail({render::kExitFailure, ok.error().describe()});
    }
  } else {
    const std::string svg = world::draw_plan_svg(**scene, options);
    std::ofstream file(out, std::ios::binary | std::ios::trunc);
    file.write(svg.data(), static_cast<std::streamsize>(svg.size()));
    file.close();
    if (!file) {
      std::error_code ignored;
      fs::remove(out, ignored);
      return fail({render::kExitFailure, out.string() + ": cannot write the SVG plan"});
    }
  }
  std::printf("marvel-render: plan of %s%s -> %s\n", (*scene)->name.c_str(),
              visit > 0 ? (", visit " + std::to_string(visit)).c_str() : " (base)",
              out.string().c_str());
  return render::kExitOk;
}

int main_impl(int argc, char** argv) {
  CLI::App app{
      "marvel-render: renders visits of the simulated world (sim/scenes) into recorded stereo "
      "sequences with ground truth (docs/tools/marvel-render.md)",
      "marvel-render"};
  app.require_subcommand(1);

  RenderArgs visit_args;
  std::string visit_scene;
  int visit_number = 0;
  std::string visit_out;
  CLI::App* visit_cmd = app.add_subcommand("visit", "Render one visit into one sequence directory");
  visit_cmd->add_option("scene", visit_scene, "Scene file (TOML, docs/scenes.md)")->required();
  visit_cmd->add_option("--visit", visit_number, "Visit number, 1-based")->required();
  visit_cmd->add_option("--out", visit_out, "The sequence directory")->required();
  add_render_options(*visit_cmd, visit_args);

  RenderArgs room_args;
  std::string room_scene;
  std::string room_out;
  CLI::App* room_cmd = app.add_subcommand("room", "Render every visit into DIR/visit-NN");
  room_cmd->add_option("scene", room_scene, "Scene file (TOML, docs/scenes.md)")->required();
  room_cmd->add_option("--out", room_out, "Directory of the visits' sequences")->required();
  add_render_options(*room_cmd, room_args);

  RenderArgs tour_args;
  std::string tour_scenes;
  std::string tour_out;
  CLI::App* tour_cmd = app.add_subcommand(
      "tour", "Render the thesis tour: every visit of every data-set room into DIR/<id>/visit-NN");
  tour_cmd->add_option("--scenes", tour_scenes, "Directory of scene files (e.g. sim/scenes)")
      ->required();
  tour_cmd->add_option("--out", tour_out, "Directory of the tour")->required();
  add_render_options(*tour_cmd, tour_args);

  std::string plan_scene;
  std::string plan_out;
  int plan_visit = 0;
  CLI::App* plan_cmd = app.add_subcommand("plan", "Draw the top-down plan as SVG or PNG");
  plan_cmd->add_option("scene", plan_scene, "Scene file (TOML, docs/scenes.md)")->required();
  plan_cmd->add_option("--out", plan_out, "FILE.svg or FILE.png")->required();
  plan_cmd->add_option("--visit", plan_visit, "Whose furniture: 0 = base scene, N = visit N")
      ->capture_default_str();

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "marvel-render: error: %s\nRun with --help for more information.\n",
                 e.what());
    return render::kExitInput;
  }

  if (*visit_cmd) {
    auto scene = render::load_scene_file(visit_scene);
    if (!scene) return fail(scene.error());
    auto jobs = render::visit_jobs(*scene, visit_number, visit_out);
    if (!jobs) return fail(jobs.error());
    return run(*jobs, visit_args, visit_out);
  }
  if (*room_cmd) {
    auto scene = render::load_scene_file(room_scene);
    if (!scene) return fail(scene.error());
    auto jobs = render::room_jobs(*scene, room_out);
    if (!jobs) return fail(jobs.error());
    return run(*jobs, room_args, room_out);
  }
  if (*tour_cmd) {
    std::vector<std::string> skipped;
    auto jobs = render::tour_jobs(tour_scenes, tour_out, &skipped);
    if (!jobs) return fail(jobs.error());
    for (const std::string& s : skipped)
      std::fprintf(stderr, "marvel-render: skipping %s\n", s.c_str());
    return run(*jobs, tour_args, tour_out);
  }
  return plan(plan_scene, plan_out, plan_visit);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return main_impl(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "marvel-render: error: %s\n", e.what());
  } catch (...) {
    std::fprintf(stderr, "marvel-render: error: unknown exception\n");
  }
  return render::kExitFailure;
}
