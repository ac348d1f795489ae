// Integration test of `marvel --board DIR --acquire OUT`: the real acquisition path on the
// host-sim board (replayed devices over a recorded sequence), and its typed failures.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "marvel/imageio/read.hpp"
#include "run_program.hpp"
#include "synthetic_sequence.hpp"

namespace fs = std::filesystem;
using namespace marvel;

namespace {

const fs::path kSourceDir = MARVEL_SOURCE_DIR;

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/// boards/host-sim/board.toml with [devices.sequence] pointing at `sequence` (absolute) and,
/// if `turntable` is not empty, that text instead of the replay turntable's table.
fs::path host_sim_copy(const fs::path& dir, const fs::path& sequence,
                       const std::string& turntable = {}) {
  std::string text = read_text(kSourceDir / "boards" / "host-sim" / "board.toml");
  if (!turntable.empty()) {
    const std::string old_table = "[devices.turntable]\nkind = \"replay\"\n";
    const std::size_t at = text.find(old_table);
    REQUIRE(at != std::string::npos);
    text.replace(at, old_table.size(), turntable);
  }
  const std::string old_line = "directory = \"../../var/sequences/tour\"";
  const std::size_t at = text.find(old_line);
  REQUIRE(at != std::string::npos);
  text.replace(at, old_line.size(), "directory = \"" + sequence.string() + "\"");
  const fs::path board = dir / "board";
  fs::create_directories(board);
  std::ofstream(board / "board.toml", std::ios::binary) << text;
  return board;
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

}  // namespace

TEST_CASE("marvel --acquire on host-sim homes, visits 8 views and writes the pairs", "[acquire]") {
  test::TempDir tmp("acquire");
  test::SyntheticOptions options;
  options.width = 288;  // the host-sim rig
  options.height = 227;
  const test::SyntheticSequence synthetic = test::make_synthetic(options);
  (void)test::write_synthetic(synthetic, tmp.path() / "sequence", sim::SequenceImageFormat::pgm);
  const fs::path board = host_sim_copy(tmp.path(), tmp.path() / "sequence");
  const fs::path out = tmp.path() / "out";

  const auto run =
      test::run_program(MARVEL_EXE, {"--board", board.string(), "--acquire", out.string()});
  INFO(run.output);
  REQUIRE(run.exit_code == 0);
  CHECK(run.output.find("camera: replay") != std::string::npos);
  CHECK(run.output.find("turntable: replay") != std::string::npos);
  CHECK(run.output.find("homed at ") != std::string::npos);
  CHECK(count(run.output, "  view ") == 8);
  CHECK(run.output.find("view 3: commanded 135 deg") != std::string::npos);
  CHECK(run.output.find("wrote 8 pairs") != std::string::npos);

  // Every view's pair is the recorded pair of the view the turntable stood at.
  for (int v = 0; v < 8; ++v) {
    INFO("view " << v);
    char name[32];
    std::snprintf(name, sizeof name, "view-%02d-left.pgm", v);
    const auto left = imageio::read_image_u8(out / name);
    REQUIRE(left.has_value());
    CHECK(*left == synthetic.left[static_cast<std::size_t>(v)]);
    std::snprintf(name, sizeof name, "view-%02d-right.pgm", v);
    const auto right = imageio::read_image_u8(out / name);
    REQUIRE(right.has_value());
    CHECK(*right == synthetic.right[static_cast<std::size_t>(v)]);
  }
  const std::string manifest = read_text(out / "acquisition.toml");
  CHECK(manifest.find("board = \"host-sim\"") != std::string::npos);
  CHECK(count(manifest, "[[view]]") == 8);
  CHECK(manifest.find("commanded_angle_deg = 315") != std::string::npos);
  CHECK(manifest.find("pairs = 8") != std::string::npos);
  CHECK(manifest.find("left_timestamp_ns = ") != std::string::npos);
  // The board has (replayed) odometry: it is read at every view and recorded, pose or error.
  CHECK(count(run.output, ", odometry ") == 8);
  CHECK(count(manifest, "odometry_x_m = ") + count(manifest, "odometry_error = ") == 8);
  CHECK(manifest.find("odometry_failures = ") != std::string::npos);
}

TEST_CASE("marvel --acquire fails with a typed message naming the board key", "[acquire]") {
  test::TempDir tmp("acquire-fail");
  SECTION("no recorded sequence") {
    const fs::path board = host_sim_copy(tmp.path(), tmp.path() / "missing");
    const auto run = test::run_program(
        MARVEL_EXE, {"--board", board.string(), "--acquire", (tmp.path() / "out").string()});
    INFO(run.output);
    CHECK(run.exit_code == 3);
    CHECK(run.output.find("marvel: acquire: devices.sequence.directory: not_found") !=
          std::string::npos);
    CHECK_FALSE(fs::exists(tmp.path() / "out" / "acquisition.toml"));
  }
  SECTION("a sequence of another image size") {
    test::SyntheticOptions options;  // 64 x 48
    (void)test::write_synthetic(test::make_synthetic(options), tmp.path() / "small");
    const fs::path board = host_sim_copy(tmp.path(), tmp.path() / "small");
    const auto run = test::run_program(
        MARVEL_EXE, {"--board", board.string(), "--acquire", (tmp.path() / "out").string()});
    INFO(run.output);
    CHECK(run.exit_code == 3);
    CHECK(run.output.find("images are 64x48, the board's rig is 288x227") != std::string::npos);
  }
  SECTION("an MKS turntable that never answers on a loopback bus") {
    (void)test::write_synthetic(test::make_synthetic({.width = 288, .height = 227}),
                                tmp.path() / "seq");
    const fs::path board = host_sim_copy(
        tmp.path(), tmp.path() / "seq",
        "[buses.sim]\nkind = \"loopback\"\n\n[devices.turntable]\nkind = \"mks-can\"\n"
        "bus = \"sim\"\nnode_id = 80\nhome_timeout_s = 2.0\n");
    const auto run = test::run_program(
        MARVEL_EXE, {"--board", board.string(), "--acquire", (tmp.path() / "out").string()});
    INFO(run.output);
    CHECK(run.output.find("turntable: mks-can node 80 on bus sim (loopback)") != std::string::npos);
    CHECK(run.exit_code == 1);
    CHECK(run.output.find("marvel: acquire: home: ") != std::string::npos);
  }
  SECTION("a SocketCAN bus this machine cannot open") {
    (void)test::write_synthetic(test::make_synthetic({.width = 288, .height = 227}),
                                tmp.path() / "seq");
    const fs::path board = host_sim_copy(
        tmp.path(), tmp.path() / "seq",
        "[buses.can0]\nkind = \"socketcan\"\ninterface = \"can0\"\n\n[devices.turntable]\n"
        "kind = \"mks-can\"\nbus = \"can0\"\nnode_id = 80\n");
    const auto run = test::run_program(
        MARVEL_EXE, {"--board", board.string(), "--acquire", (tmp.path() / "out").string()});
    INFO(run.output);
    CHECK(run.exit_code == 3);
    CHECK(run.output.find("marvel: acquire: buses.can0: ") != std::string::npos);
    CHECK(run.output.find("socketcan bus can0") != std::string::npos);
  }
  SECTION("a hardware board without its devices on this machine") {
    for (const char* name : {"hil-bench-can", "hil-bench-gpio", "can-robot", "gpio-robot"}) {
      INFO(name);
      const auto run =
          test::run_program(MARVEL_EXE, {"--board", (kSourceDir / "boards" / name).string(),
                                         "--acquire", (tmp.path() / name).string()});
      INFO(run.output);
      CHECK(run.exit_code == 3);
      // The camera opens first: no video nodes here.
      CHECK(run.output.find("marvel: acquire: devices.camera.left: device_not_found") !=
            std::string::npos);
    }
  }
}
