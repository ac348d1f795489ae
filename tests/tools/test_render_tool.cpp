// Unit tests of marvel-render's library: seeds, job lists, target checks, poses, progress, plans.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include "marvel/tools/render/plan_raster.hpp"
#include "marvel/tools/render/progress.hpp"
#include "marvel/tools/render/render_jobs.hpp"
#include "temp_dir.hpp"

namespace fs = std::filesystem;
namespace render = marvel::tools::render;
namespace world = marvel::sim::world;
using marvel::imageio::Rgb8;

namespace {

const fs::path kScenes = fs::path(MARVEL_SOURCE_DIR) / "sim" / "scenes";

std::shared_ptr<const world::Scene> scene(const std::string& file) {
  auto loaded = render::load_scene_file(kScenes / file);
  if (!loaded) FAIL(loaded.error().message);
  return *loaded;
}

void touch(const fs::path& path) { std::ofstream(path) << "x"; }

int count_colour(const marvel::imageio::ImageRgb8& image, Rgb8 colour) {
  int n = 0;
  for (const Rgb8 p : image.pixels()) n += p == colour ? 1 : 0;
  return n;
}

}  // namespace

TEST_CASE("render tool: visit seeds depend on the run seed, the room and the visit", "[tools]") {
  const std::uint64_t base = render::visit_seed(1, "914", 3);
  CHECK(render::visit_seed(1, "914", 3) == base);
  CHECK(render::visit_seed(2, "914", 3) != base);
  CHECK(render::visit_seed(1, "913", 3) != base);
  CHECK(render::visit_seed(1, "914", 4) != base);
  std::set<std::uint64_t> seeds;
  for (const char* room : {"913", "914", "915", "9PR"}) {
    for (int v = 1; v <= 12; ++v) seeds.insert(render::visit_seed(1, room, v));
  }
  CHECK(seeds.size() == 48);
}

TEST_CASE("render tool: the tour holds the dated rooms' visits, not the corridor", "[tools]") {
  CHECK(render::is_data_set_room(*scene("room914.toml")));
  CHECK(render::is_data_set_room(*scene("room9pr.toml")));
  CHECK_FALSE(render::is_data_set_room(*scene("corridor9.toml")));

  std::vector<std::string> skipped;
  const auto jobs = render::tour_jobs(kScenes, "tour", &skipped);
  REQUIRE(jobs);
  // The thesis protocol (Section 8.1): Rooms 913, 914, 915 with 12 visits each, 9PR with one.
  CHECK(jobs->size() == 37);
  std::set<std::string> dirs;
  for (const auto& job : *jobs) {
    dirs.insert(job.out.generic_string());
    CHECK(job.visit >= 1);
    CHECK(job.visit <= static_cast<int>(job.scene->visits.size()));
    CHECK(job.out.filename().string() == render::visit_directory_name(job.visit));
  }
  CHECK(dirs.size() == jobs->size());
  CHECK(dirs.contains("tour/914/visit-12"));
  CHECK(dirs.contains("tour/9PR/visit-01"));
  CHECK_FALSE(dirs.contains("tour/corridor-9/visit-01"));
  REQUIRE(skipped.size() == 1);
  CHECK(skipped[0].find("corridor9.toml") != std::string::npos);

  const auto missing = render::tour_jobs(kScenes / "no-such-dir", "tour", nullptr);
  REQUIRE_FALSE(missing);
  CHECK(missing.error().exit_code == render::kExitInput);
}

TEST_CASE("render tool: visit numbers are checked, room jobs name visit-NN", "[tools]") {
  const auto room = scene("room913.toml");
  CHECK(render::visit_jobs(room, 12, "out"));
  for (const int bad : {0, 13, -1}) {
    const auto jobs = render::visit_jobs(room, bad, "out");
    REQUIRE_FALSE(jobs);
    CHECK(jobs.error().exit_code == render::kExitInput);
    CHECK(jobs.error().message.find("room913.toml") != std::string::npos);
    CHECK(jobs.error().message.find("1..12") != std::string::npos);
  }
  const auto all = render::room_jobs(room, "out");
  REQUIRE(all);
  REQUIRE(all->size() == 12);
  CHECK(all->front().out == fs::path("out") / "visit-01");
  CHECK(all->back().out == fs::path("out") / "visit-12");
}

TEST_CASE("render tool: a bad scene file is an input error naming file and line", "[tools]") {
  marvel::test::TempDir dir("marvel-render-unit");
  REQUIRE(!dir.path().empty());
  std::ofstream(dir / "bad.toml") << "[scene]\nid = \"x\"\n[room]\nsize = [10, 10]\n"
                                     "wall_height = 9\nfloor_reflectance = 7\n";
  const auto loaded = render::load_scene_file(dir / "bad.toml");
  REQUIRE_FALSE(loaded);
  CHECK(loaded.error().exit_code == render::kExitInput);
  INFO(loaded.error().message);
  CHECK(loaded.error().message.find("bad.toml:6:") != std::string::npos);
}

TEST_CASE("render tool: existing sequences are refused, or cleared with force", "[tools]") {
  marvel::test::TempDir dir("marvel-render-unit");
  REQUIRE(!dir.path().empty());
  const fs::path seq = dir / "visit-01";
  fs::create_directories(seq);
  const std::vector<render::VisitJob> jobs = {{nullptr, 1, seq}};
  CHECK(render::prepare_targets(jobs, false));  // no manifest: nothing to protect
  for (const char* f : {"sequence.toml", "view-000-left.png", "view-017-right.pgm",
                        "view-003-left-disparity.pfm", "notes.txt", "view-x-left.png"}) {
    touch(seq / f);
  }
  const auto refused = render::prepare_targets(jobs, false);
  REQUIRE_FALSE(refused);
  CHECK(refused.error().exit_code == render::kExitFailure);
  CHECK(refused.error().message.find("already holds a sequence") != std::string::npos);
  CHECK(refused.error().message.find("--force") != std::string::npos);
  CHECK(fs::exists(seq / "sequence.toml"));

  REQUIRE(render::prepare_targets(jobs, true));
  CHECK_FALSE(fs::exists(seq / "sequence.toml"));
  CHECK_FALSE(fs::exists(seq / "view-000-left.png"));
  CHECK_FALSE(fs::exists(seq / "view-017-right.pgm"));
  CHECK_FALSE(fs::exists(seq / "view-003-left-disparity.pfm"));
  // Only the writer's own files go.
  CHECK(fs::exists(seq / "notes.txt"));
  CHECK(fs::exists(seq / "view-x-left.png"));
}

TEST_CASE("render tool: rig poses are the sequence format's (metres, x axis right)", "[tools]") {
  // Looking north (+y): the rig's x axis points east, so theta is 0.
  const auto north = render::to_rig_pose({{10.0, 5.0}, std::numbers::pi / 2});
  CHECK(north.x_m == Approx(3.048));
  CHECK(north.y_m == Approx(1.524));
  CHECK(north.theta_rad == Approx(0.0).margin(1e-12));
  // Looking east: x axis points south, theta -90 deg.
  CHECK(render::to_rig_pose({{0, 0}, 0.0}).theta_rad == Approx(-std::numbers::pi / 2));
  // Looking south-west (225 deg): theta 135 deg, kept in [-pi, pi).
  CHECK(render::to_rig_pose({{0, 0}, 1.25 * std::numbers::pi}).theta_rad ==
        Approx(0.75 * std::numbers::pi));
  CHECK(render::views_per_visit(world::AcquisitionMode::turntable) == 8);
  CHECK(render::views_per_visit(world::AcquisitionMode::robot_turn) == 18);
}

TEST_CASE("render tool: progress lines show counts, elapsed time and ETA", "[tools]") {
  CHECK(render::format_duration(0) == "0:00");
  CHECK(render::format_duration(65.9) == "1:05");
  CHECK(render::format_duration(3723) == "1:02:03");
  CHECK(render::format_duration(-3) == "0:00");
  CHECK(render::format_duration(std::nan("")) == "0:00");

  render::ProgressSnapshot s{
      .visits_done = 1, .visits_total = 4, .views_done = 8, .views_total = 32, .elapsed_s = 10.0};
  CHECK(render::eta_seconds(s) == Approx(30.0));
  CHECK(render::format_progress_bar(s, 8) ==
        "[##------] 1/4 visits  8/32 views  0:10 elapsed  ETA 0:30");
  s.views_done = 0;
  CHECK(render::eta_seconds(s) < 0);
  CHECK(render::format_progress_bar(s, 4).find("ETA --:--") != std::string::npos);
  s.views_done = 32;
  s.visits_done = 4;
  CHECK(render::format_progress_bar(s, 4).starts_with("[####] 4/4 visits"));
  CHECK(render::format_visit_line(s, "914 visit 3", fs::path("t") / "914" / "visit-03", 8) ==
        "[4/4] 914 visit 3 -> " + (fs::path("t") / "914" / "visit-03").string() +
            " (8 views; 0:10 elapsed, ETA 0:00)");

  // Not a terminal: one line per finished visit, nothing per view.
  marvel::test::TempDir dir("marvel-render-unit");
  REQUIRE(!dir.path().empty());
  std::FILE* file = std::fopen((dir / "log").c_str(), "w+");
  REQUIRE(file != nullptr);
  {
    render::Progress progress(2, 16, file, false);
    for (int i = 0; i < 8; ++i) progress.view_done();
    progress.visit_done("913 visit 1", "a", 8);
    for (int i = 0; i < 8; ++i) progress.view_done();
    progress.visit_done("913 visit 2", "b", 8);
    progress.finish();
    CHECK(progress.snapshot().views_done == 16);
  }
  std::fclose(file);
  std::ifstream in(dir / "log");
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  REQUIRE(lines.size() == 2);
  CHECK(lines[0].starts_with("[1/2] 913 visit 1 -> a (8 views;"));
  CHECK(lines[1].starts_with("[2/2] 913 visit 2 -> b (8 views;"));
}

TEST_CASE("render tool: the canvas fills polygons, strokes and circles by pixel centres",
          "[tools]") {
  constexpr Rgb8 kRed{255, 0, 0};
  render::Canvas canvas(20, 10, Rgb8{255, 255, 255});
  canvas.fill_polygon({{2, 2}, {12, 2}, {12, 6}, {2, 6}}, kRed);
  CHECK(count_colour(canvas.image(), kRed) == 40);  // 10 x 4 pixels exactly
  CHECK(canvas.image()(2, 2) == kRed);
  CHECK(canvas.image()(11, 5) == kRed);
  CHECK(canvas.image()(12, 5) == Rgb8{255, 255, 255});
  // Half-transparent blending over white.
  canvas.fill_polygon({{14, 0}, {16, 0}, {16, 1}, {14, 1}}, Rgb8{0, 0, 0}, 0.5);
  CHECK(canvas.image()(14, 0) == Rgb8{128, 128, 128});
  // Drawing outside the canvas is clipped, never out of bounds.
  canvas.fill_polygon({{-50, -50}, {70, -50}, {70, -40}}, kRed);
  canvas.line({-100, 8}, {100, 8}, 1.0, Rgb8{0, 0, 255});
  CHECK(count_colour(canvas.image(), Rgb8{0, 0, 255}) == 20);
  render::Canvas circle(21, 21, Rgb8{0, 0, 0});
  circle.fill_circle({10.5, 10.5}, 5.0, kRed);
  const int area = count_colour(circle.image(), kRed);
  CHECK(std::abs(area - 79) <= 4);  // pi r^2 = 78.5
}

TEST_CASE("render tool: the PNG plan has the SVG's size and shows floor, windows and poses",
          "[tools]") {
  const auto room = scene("room914.toml");
  const auto image = render::rasterise_plan(*room, {.visit = 9});
  double minx = 1e9, maxx = -1e9, miny = 1e9, maxy = -1e9;
  for (const auto v : room->room.floor_ft) {
    minx = std::min(minx, v.x);
    maxx = std::max(maxx, v.x);
    miny = std::min(miny, v.y);
    maxy = std::max(maxy, v.y);
  }
  CHECK(image.width() == static_cast<int>(std::ceil((maxx - minx + 4) * 30)));
  CHECK(image.height() == static_cast<int>(std::ceil((maxy - miny + 4) * 30 + 24)));
  CHECK(count_colour(image, Rgb8{0xf4, 0xf1, 0xea}) > image.width() * image.height() / 4);
  CHECK(count_colour(image, Rgb8{0x6a, 0xa7, 0xe0}) > 100);  // the windows
  CHECK(count_colour(image, Rgb8{0xd0, 0x20, 0x20}) > 50);   // visit 9's pose
  CHECK(count_colour(image, Rgb8{0x20, 0x50, 0xc0}) > 50);   // the other poses
  // The furniture differs between visits, so the plans do too.
  CHECK(render::rasterise_plan(*room, {.visit = 1}) != image);
}
