// The main job with a robot that turns in place (thesis 2.3.5): marvel on a copy of the host-sim
// board set to robot-turning, over an 18-view robot-turning recording of the corridor (a bare
// wall in several views), rendered here. The turn's rotations come from the images; the
// recording's true angles check the headings the data set was built with.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "run_program.hpp"

namespace fs = std::filesystem;

namespace {

/// The host-sim board with its acquisition switched to a robot turning through 18 views.
std::string robot_turning_board(const std::string& text) {
  std::string out = text;
  const auto set = [&out](const std::string& from, const std::string& to) {
    const std::size_t at = out.find(from);
    REQUIRE(at != std::string::npos);
    out.replace(at, from.size(), to);
  };
  set("mode = \"turntable\"", "mode = \"robot-turning\"");
  set("views = 8", "views = 18");
  set("step_angle_deg = 45.0", "step_angle_deg = 20.0");
  return out;
}

}  // namespace

TEST_CASE("marvel on a robot turning in place measures the turn from the images",
          "[firmware][turning]") {
  const fs::path root = fs::temp_directory_path() / "marvel-turning-job-test";
  fs::remove_all(root);
  fs::create_directories(root / "boards" / "host-sim");
  std::ifstream in(fs::path(MARVEL_SOURCE_DIR) / "boards" / "host-sim" / "board.toml");
  std::stringstream board_text;
  board_text << in.rdbuf();
  std::ofstream(root / "boards" / "host-sim" / "board.toml")
      << robot_turning_board(board_text.str());
  const fs::path sequence = root / "corridor";
  const auto rendered = marvel::test::run_program(
      MARVEL_RENDER_EXE, {"visit", std::string(MARVEL_SOURCE_DIR) + "/sim/scenes/corridor9.toml",
                          "--visit", "1", "--mode", "robot-turning", "--out", sequence.string()});
  INFO(rendered.output);
  REQUIRE(rendered.exit_code == 0);

  const auto run = marvel::test::run_program(
      MARVEL_EXE,
      {"--board", (root / "boards" / "host-sim").string(), "--tour", sequence.string(), "--fresh"});
  INFO(run.output);
  REQUIRE(run.exit_code == 0);
  CHECK(run.output.find("visit corridor       new") != std::string::npos);
  // "turn: 18 steps: E from edges, P from profiles, W from weak profiles, C by the loop
  // closure, O odometry (residual R deg); B bare views; headings max error H deg"
  const std::size_t at = run.output.find("turn: ");
  REQUIRE(at != std::string::npos);
  int steps = -1, edges = -1, profiles = -1, weak = -1, closed = -1, odometry = -1, bare = -1;
  double residual = 0.0, heading_error = -1.0;
  const int fields = std::sscanf(
      run.output.c_str() + at,
      "turn: %d steps: %d from edges, %d from profiles, %d from weak profiles, %d by the loop "
      "closure, %d odometry (residual %lf deg); %d bare views; headings max error %lf deg",
      &steps, &edges, &profiles, &weak, &closed, &odometry, &residual, &bare, &heading_error);
  REQUIRE(fields == 9);
  CHECK(std::fabs(residual) <= 1.0);
  CHECK(steps == 18);
  CHECK(edges + profiles + weak + closed + odometry == steps);
  CHECK(odometry == 0);
  // The corridor's bare wall: some views are bare and their steps are measured on the weak
  // crossings (measured: 4 bare views, 5 steps; every heading within 0.06 deg of the truth).
  CHECK(bare >= 1);
  CHECK(weak >= 1);
  CHECK(edges + profiles + weak >= 17);
  CHECK(heading_error <= 0.5);
  fs::remove_all(root);
}
