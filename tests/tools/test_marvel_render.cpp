// Integration tests of the built marvel-render program: sequences, determinism, errors, plans.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include "marvel/imageio/read.hpp"
#include "marvel/sim/sequence/pfm.hpp"
#include "marvel/sim/sequence/sequence_reader.hpp"
#include "run_program.hpp"
#include "temp_dir.hpp"

namespace fs = std::filesystem;
using marvel::sim::read_sequence;
using marvel::sim::Sequence;

namespace {

const fs::path kScenes = fs::path(MARVEL_SOURCE_DIR) / "sim" / "scenes";
const fs::path kRoom914 = kScenes / "room914.toml";

using marvel::test::RunResult;

RunResult run(const std::vector<std::string>& args) {
  return marvel::test::run_program(MARVEL_RENDER_EXE, args);
}

/// Every file of a directory (not recursive) by name, with its bytes.
std::map<std::string, std::vector<std::uint8_t>> files_of(const fs::path& dir) {
  std::map<std::string, std::vector<std::uint8_t>> files;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.is_regular_file()) {
      files[entry.path().filename().string()] = marvel::test::read_bytes(entry.path());
    }
  }
  return files;
}

Sequence read_back(const fs::path& dir) {
  auto sequence = read_sequence(dir);
  if (!sequence) FAIL(sequence.error().describe());
  return std::move(*sequence);
}

/// Checks a turntable sequence of `views` views with full ground truth.
void check_rendered_visit(const Sequence& seq, const std::string& room, int views) {
  CHECK(seq.header.mode == marvel::sim::AcquisitionMode::turntable);
  CHECK(seq.header.source.starts_with("marvel-render"));
  CHECK(seq.header.rig.image == marvel::core::ImageSize{288, 227});
  REQUIRE(seq.header.visit_truth);
  CHECK(seq.header.visit_truth->room == room);
  REQUIRE(seq.header.visit_truth->pose);
  REQUIRE(static_cast<int>(seq.views.size()) == views);
  for (const auto& view : seq.views) {
    INFO("view " << view.index);
    CHECK(view.commanded_angle_deg == Approx(45.0 * view.index));
    REQUIRE(view.truth.rig_pose);
    REQUIRE(view.truth.angle_deg);
    // The turntable's true angle is within its 2 deg error of the command.
    CHECK(std::abs(*view.truth.angle_deg - view.commanded_angle_deg) <= 2.0 + 1e-9);
    CHECK(view.truth.rig_pose->x_m == Approx(seq.header.visit_truth->pose->x_m));
    CHECK(view.truth.rig_pose->y_m == Approx(seq.header.visit_truth->pose->y_m));
    CHECK_FALSE(view.truth.left_disparity_file.empty());
    CHECK_FALSE(view.truth.left_depth_file.empty());
    CHECK_FALSE(view.odometry);
  }
}

}  // namespace

TEST_CASE("marvel-render visit: one visit of Room 914 as a sequence with ground truth",
          "[integration][tools]") {
  marvel::test::TempDir dir("marvel-render-it");
  REQUIRE(!dir.path().empty());
  const fs::path a = dir / "a";
  const auto first =
      run({"visit", kRoom914.string(), "--visit", "3", "--out", a.string(), "--seed", "7"});
  INFO(first.output);
  REQUIRE(first.exit_code == 0);
  // Without a terminal: one line per finished visit.
  CHECK(first.output.find("[1/1] 914 visit 3 -> ") != std::string::npos);

  const Sequence seq = read_back(a);
  check_rendered_visit(seq, "914", 8);
  // The images and the truth maps decode at the rig's size; disparities are positive or +inf.
  marvel::imageio::DecodeScratch scratch;
  marvel::imageio::Image8 left(288, 227);
  REQUIRE(marvel::imageio::read_image_u8_into(seq.file(seq.views[2].left_image), left.view(), {},
                                              scratch));
  const auto disparity = marvel::sim::read_pfm(seq.file(seq.views[2].truth.left_disparity_file));
  REQUIRE(disparity);
  REQUIRE(disparity->size() == left.size());
  int finite = 0;
  for (const float d : disparity->pixels()) {
    REQUIRE((d > 0.0F || std::isinf(d)));
    finite += std::isfinite(d) ? 1 : 0;
  }
  CHECK(finite > 288 * 227 / 2);

  SECTION("the same seed gives the same bytes, another seed other images") {
    const fs::path b = dir / "b";
    const fs::path c = dir / "c";
    REQUIRE(run({"visit", kRoom914.string(), "--visit", "3", "--out", b.string(), "--seed", "7"})
                .exit_code == 0);
    REQUIRE(run({"visit", kRoom914.string(), "--visit", "3", "--out", c.string(), "--seed", "8"})
                .exit_code == 0);
    const auto fa = files_of(a);
    const auto fb = files_of(b);
    const auto fc = files_of(c);
    CHECK(fa.size() == 1 + 8 * 4);  // manifest, left, right, disparity, depth
    CHECK(fa == fb);
    int differing = 0;
    for (const auto& [name, bytes] : fa) {
      if (name.ends_with(".png") && fc.at(name) != bytes) ++differing;
    }
    CHECK(differing == 16);  // every image's noise differs
  }

  SECTION("a second run refuses to overwrite; --force replaces the sequence") {
    const auto again = run({"visit", kRoom914.string(), "--visit", "3", "--out", a.string()});
    INFO(again.output);
    CHECK(again.exit_code == 1);
    CHECK(again.output.find("already holds a sequence") != std::string::npos);
    CHECK(again.output.find("--force") != std::string::npos);
    CHECK(read_back(a).views.size() == 8);  // untouched

    const auto before = files_of(a);
    const auto forced = run({"visit", kRoom914.string(), "--visit", "3", "--out", a.string(),
                             "--seed", "7", "--force"});
    INFO(forced.output);
    REQUIRE(forced.exit_code == 0);
    CHECK(files_of(a) == before);
  }
}

TEST_CASE("marvel-render visit: robot turning gives 18 views with odometry, PGM, no maps",
          "[integration][tools]") {
  marvel::test::TempDir dir("marvel-render-it");
  REQUIRE(!dir.path().empty());
  const fs::path out = dir / "robot";
  const auto result =
      run({"visit", (kScenes / "room9pr.toml").string(), "--visit", "1", "--out", out.string(),
           "--mode", "robot-turning", "--format", "pgm", "--no-truth", "--jobs", "2"});
  INFO(result.output);
  REQUIRE(result.exit_code == 0);
  const Sequence seq = read_back(out);
  CHECK(seq.header.mode == marvel::sim::AcquisitionMode::robot_turning);
  REQUIRE(seq.views.size() == 18);
  for (const auto& view : seq.views) {
    INFO("view " << view.index);
    CHECK(view.left_image.ends_with(".pgm"));
    CHECK(view.commanded_angle_deg == Approx(20.0 * view.index));
    REQUIRE(view.odometry);
    CHECK(view.odometry->pose.theta_rad ==
          Approx(view.reported_angle_deg * std::numbers::pi / 180.0));
    REQUIRE(view.truth.angle_deg);
    CHECK(view.truth.rig_pose);
    CHECK(view.truth.left_disparity_file.empty());
    CHECK(view.truth.left_depth_file.empty());
  }
  // Slip: the robot's true turn drifts away from its odometry.
  CHECK(*seq.views.back().truth.angle_deg != seq.views.back().reported_angle_deg);
}

TEST_CASE("marvel-render: input errors exit 2 with the file, line and key",
          "[integration][tools]") {
  marvel::test::TempDir dir("marvel-render-it");
  REQUIRE(!dir.path().empty());
  const fs::path bad = dir / "broken.toml";
  std::ofstream(bad) << "[scene]\nid = \"broken\"\n[room]\nsize = [12, 10]\n"
                        "wall_height = \"9'0\\\"\"\nwall = { grey = 300 }\n";
  const auto broken = run({"room", bad.string(), "--out", (dir / "x").string()});
  INFO(broken.output);
  CHECK(broken.exit_code == 2);
  CHECK(broken.output.find(bad.string() + ":6:") != std::string::npos);
  CHECK(broken.output.find("room.wall") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "x"));

  const auto missing =
      run({"visit", (dir / "none.toml").string(), "--visit", "1", "--out", (dir / "y").string()});
  CHECK(missing.exit_code == 2);
  CHECK(missing.output.find("none.toml") != std::string::npos);

  const auto bad_visit =
      run({"visit", kRoom914.string(), "--visit", "13", "--out", (dir / "z").string()});
  CHECK(bad_visit.exit_code == 2);
  CHECK(bad_visit.output.find("1..12") != std::string::npos);

  const auto bad_mode = run({"visit", kRoom914.string(), "--visit", "1", "--out",
                             (dir / "z").string(), "--mode", "spin"});
  CHECK(bad_mode.exit_code == 2);
  CHECK(bad_mode.output.find("--mode") != std::string::npos);
  CHECK(run({"visit", kRoom914.string(), "--out", (dir / "z").string()}).exit_code == 2);
  CHECK(run({}).exit_code == 2);
  CHECK(run({"--help"}).exit_code == 0);

  // An output that cannot be a directory is an output error (1), never a crash.
  std::ofstream(dir / "file") << "x";
  const auto unwritable =
      run({"visit", kRoom914.string(), "--visit", "1", "--out", (dir / "file" / "seq").string()});
  INFO(unwritable.output);
  CHECK(unwritable.exit_code == 1);
  CHECK(unwritable.output.find("file") != std::string::npos);
}

TEST_CASE("marvel-render plan: SVG and PNG plans", "[integration][tools]") {
  marvel::test::TempDir dir("marvel-render-it");
  REQUIRE(!dir.path().empty());
  const fs::path svg = dir / "plans" / "914.svg";
  const fs::path png = dir / "plans" / "914.png";
  REQUIRE(run({"plan", kRoom914.string(), "--out", svg.string(), "--visit", "9"}).exit_code == 0);
  REQUIRE(run({"plan", kRoom914.string(), "--out", png.string(), "--visit", "9"}).exit_code == 0);
  const auto svg_bytes = marvel::test::read_bytes(svg);
  const std::string text(svg_bytes.begin(), svg_bytes.end());
  CHECK(text.starts_with("<svg"));
  CHECK(text.find("Room 914 - visit 9") != std::string::npos);
  const auto image = marvel::imageio::read_image_rgb8(png);
  REQUIRE(image);
  CHECK(image->width() > 100);
  CHECK(image->height() > 100);
  std::set<std::uint32_t> colours;
  for (const auto p : image->pixels()) colours.insert((p.r << 16U) | (p.g << 8U) | p.b);
  CHECK(colours.size() >= 6);  // white, floor, grid, walls, furniture shades, poses
  CHECK(run({"plan", kRoom914.string(), "--out", (dir / "p.jpg").string()}).exit_code == 2);
  CHECK(run({"plan", kRoom914.string(), "--out", png.string(), "--visit", "13"}).exit_code == 2);
}

// Hidden: run by its own CTest test (tests/tools/CMakeLists.txt), not discovered with the rest.
TEST_CASE("marvel-render tour: the thesis tour renders with 2 jobs and reads back", "[.tour]") {
  const fs::path out = fs::path(MARVEL_BINARY_DIR) / "var" / "sequences" / "tour";
  const auto result =
      run({"tour", "--scenes", kScenes.string(), "--out", out.string(), "--jobs", "2", "--force"});
  INFO(result.output);
  REQUIRE(result.exit_code == 0);
  CHECK(result.output.find("skipping") != std::string::npos);  // the corridor
  std::map<std::string, int> per_room;
  int sequences = 0;
  for (const auto& room : fs::directory_iterator(out)) {
    for (const auto& visit : fs::directory_iterator(room.path())) {
      INFO(visit.path().string());
      const Sequence seq = read_back(visit.path());
      check_rendered_visit(seq, room.path().filename().string(), 8);
      ++per_room[room.path().filename().string()];
      ++sequences;
    }
  }
  // The thesis protocol (Section 8.1): 913, 914, 915 with 12 visits each, 9PR with one.
  CHECK(sequences == 37);
  CHECK(per_room == std::map<std::string, int>{{"913", 12}, {"914", 12}, {"915", 12}, {"9PR", 1}});
}
