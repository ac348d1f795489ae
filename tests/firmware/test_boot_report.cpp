// Unit tests of the boot report, the rig figures (thesis Table 2.1) and the arena dispatch.
#include <catch2/catch.hpp>

#include <filesystem>
#include <sstream>
#include <string>
#include <string_view>

#include "boot_report.hpp"
#include "core_arenas.hpp"
#include "firmware_cli.hpp"
#include "marvel/boards/board_loader.hpp"
#include "marvel/core/arena.hpp"
#include "mission.hpp"
#include "rig_figures.hpp"

namespace fs = std::filesystem;

namespace {

const fs::path kHostSim = fs::path(MARVEL_SOURCE_DIR) / "boards" / "host-sim";
constexpr double kMmPerFoot = 304.8;

bool contains(std::string_view text, std::string_view part) {
  return text.find(part) != std::string_view::npos;
}

/// The thesis rig of Section 2.3.2, built here independently of any board file.
marvel::core::StereoRig thesis_rig() {
  return {.image = {288, 227},
          .pixel_width_mm = 0.0276,
          .pixel_height_mm = 0.0268,
          .focal_length_mm = 8.5,
          .baseline_mm = 4.0 * 25.4,
          .camera_height_mm = 44.625 * 25.4,
          .left_centre = {158.415, 112.75},
          .right_centre = {152.915, 111.585}};
}

}  // namespace

TEST_CASE("depth uncertainty reproduces thesis Table 2.1", "[firmware]") {
  // Table 2.1, y-coordinate columns (feet): true, min, max.
  struct Row {
    double true_ft, min_ft, max_ft;
  };
  const Row table[] = {{10.0, 9.111, 11.081}, {15.0, 13.085, 17.572}, {20.0, 16.734, 24.850}};
  const marvel::core::StereoRig rig = thesis_rig();
  for (const Row& row : table) {
    INFO(row.true_ft);
    const auto u = marvel::firmware::depth_uncertainty(rig, row.true_ft * kMmPerFoot);
    // The thesis rounded its constants; agreement to 0.02 ft (6 mm) is what it supports.
    CHECK(u.min_mm / kMmPerFoot == Approx(row.min_ft).margin(0.02));
    CHECK(u.max_mm / kMmPerFoot == Approx(row.max_ft).margin(0.02));
    CHECK(marvel::firmware::depth_mm(rig, u.disparity_px) == Approx(row.true_ft * kMmPerFoot));
  }
}

TEST_CASE("field of view of the thesis rig", "[firmware]") {
  // 2.3.2 says "roughly 55 deg"; the 288 x 0.0276 mm image over f = 8.5 mm gives ~50 deg
  // horizontally and ~61 deg diagonally.
  const auto fov = marvel::firmware::field_of_view(thesis_rig());
  CHECK(fov.horizontal_deg == Approx(50.1).margin(0.1));
  CHECK(fov.vertical_deg == Approx(39.4).margin(0.1));
  CHECK(fov.diagonal_deg > fov.horizontal_deg);
  CHECK(fov.diagonal_deg == Approx(61.0).margin(0.2));
}

TEST_CASE("one static arena per compiled profile, chosen by name", "[firmware]") {
  for (const marvel::core::CapacityProfile* profile : marvel::core::kCapacityProfiles) {
    INFO(profile->name);
    const auto info = marvel::firmware::core_arena_info(profile->name);
    REQUIRE(info.has_value());
    CHECK(info->profile == profile);
    CHECK(info->bytes > 0);
    // The same call returns the same static object.
    CHECK(marvel::firmware::core_arena_info(profile->name)->address == info->address);
  }
  const auto thesis = marvel::firmware::core_arena_info("thesis-288x227");
  REQUIRE(thesis.has_value());
  CHECK(thesis->bytes == sizeof(marvel::core::CoreArena<marvel::core::profiles::thesis_288x227>));
  CHECK(thesis->address != marvel::firmware::core_arena_info("vga-640x480")->address);
  CHECK(marvel::firmware::compiled_arena_bytes()[0] == thesis->bytes);
  const auto none = marvel::firmware::core_arena_info("no-such-profile");
  REQUIRE_FALSE(none.has_value());
  CHECK(none.error() == marvel::core::Error::not_found);
}

TEST_CASE("boot report of the host-sim board", "[firmware]") {
  const auto board = marvel::boards::load_board(kHostSim);
  REQUIRE(board.has_value());
  const auto arena = marvel::firmware::core_arena_info(board->capacity->name);
  REQUIRE(arena.has_value());
  std::ostringstream out;
  marvel::firmware::write_boot_report(out, "9.9.9", *board, *arena);
  const std::string report = out.str();
  INFO(report);
  CHECK(report.starts_with("marvel 9.9.9"));
  CHECK(contains(report, board->board.name));
  CHECK(contains(report, "288x227 px (capture 576x454, averaged 2x2)"));
  CHECK(contains(report, "101.6 mm (4 in)"));
  CHECK(contains(report, "(158.415, 112.75) px"));
  CHECK(contains(report, std::to_string(arena->bytes) + " bytes"));
  CHECK(contains(report, "max edge points"));
  CHECK(contains(report, std::to_string(board->capacity->max_models)));
  CHECK(contains(report, "25 ms"));
  CHECK(contains(
      report,
      "file: directory " +
          std::get<marvel::boards::FileStorageConfig>(board->devices.storage).directory.string()));
}

TEST_CASE("boot report lists the buses and the devices on each", "[firmware]") {
  const fs::path boards = fs::path(MARVEL_SOURCE_DIR) / "boards";
  std::ostringstream out;
  for (const char* name : {"hil-bench-can", "hil-bench-gpio", "host-sim"}) {
    const auto board = marvel::boards::load_board(boards / name);
    REQUIRE(board.has_value());
    const auto arena = marvel::firmware::core_arena_info(board->capacity->name);
    REQUIRE(arena.has_value());
    std::ostringstream one;
    marvel::firmware::write_boot_report(one, "9.9.9", *board, *arena);
    const std::string report = one.str();
    INFO(name << ":\n" << report);
    const std::size_t buses = report.find("\nbuses\n");
    const std::size_t devices = report.find("\ndevices\n");
    REQUIRE(buses != std::string::npos);
    REQUIRE(devices != std::string::npos);
    CHECK(buses < devices);
    const std::string section = report.substr(buses, devices - buses);
    if (std::string_view(name) == "hil-bench-can") {
      CHECK(contains(section,
                     "  vcan0                 socketcan: interface vcan0; turntable mks-can node "
                     "80, odometry odrive-can nodes 0/1"));
      CHECK(contains(report, "mks-can: bus vcan0 (vcan0), node id 80"));
      CHECK(contains(report, "odrive-can: bus vcan0 (vcan0), nodes 0/1"));
    } else {
      CHECK(contains(section, "\nbuses\n  (none)"));
    }
  }
}

TEST_CASE("the command line in-process: version, schema, usage and config errors", "[firmware]") {
  const auto run = [](std::initializer_list<const char*> args, std::string& out_text,
                      std::string& err_text) {
    std::vector<const char*> argv{"marvel"};
    argv.insert(argv.end(), args.begin(), args.end());
    std::ostringstream out;
    std::ostringstream err;
    const int code = marvel::firmware::run(static_cast<int>(argv.size()), argv.data(), out, err);
    out_text = out.str();
    err_text = err.str();
    return code;
  };
  std::string out;
  std::string err;
  CHECK(run({"--version"}, out, err) == marvel::firmware::kExitOk);
  CHECK(out == std::string("marvel ") + MARVEL_VERSION + "\n");
  CHECK(run({"--schema"}, out, err) == marvel::firmware::kExitOk);
  CHECK(contains(out, "rig.focal_length_mm  number [mm], required, must be > 0 and <= 100"));
  CHECK(run({}, out, err) == marvel::firmware::kExitUsageError);
  CHECK(run({"--board", "no-such-marvel-board-dir"}, out, err) ==
        marvel::firmware::kExitConfigError);
  CHECK(contains(err, "no-such-marvel-board-dir/board.toml: file not found"));
  const std::string dir = kHostSim.string();
  CHECK(run({"--board", dir.c_str(), "--report"}, out, err) == marvel::firmware::kExitOk);
  CHECK(contains(out, "boot report"));
}

// The mission recognises with the parameters the thesis protocol was measured with for its data
// points (core::pipeline::recognition_params_for), at the board's grid size.
TEST_CASE("the mission's recognition parameters are the protocol's, at the board's grid",
          "[firmware]") {
  const auto board = marvel::boards::load_board(kHostSim);
  REQUIRE(board.has_value());
  const auto config = marvel::firmware::mission_config_for(*board);
  REQUIRE(config.has_value());
  const auto expected =
      marvel::core::pipeline::recognition_params_for(config->data_set.point_position);
  const auto& got = config->places.recognition;
  CHECK(got.recognition_radius_squares == expected.recognition_radius_squares);
  CHECK(got.variance_small_squares2 == expected.variance_small_squares2);
  CHECK(got.variance_change_squares2 == expected.variance_change_squares2);
  CHECK(got.grid_size_ft == board->grid.size_ft);
  // Feature-mean points (the data sets' default) test matches within 0.8 squares.
  CHECK(config->data_set.point_position == marvel::core::pipeline::PointPosition::feature_mean);
  CHECK(got.recognition_radius_squares == Approx(0.8));
}
