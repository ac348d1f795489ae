// Tests of the board loader: the shipped host-sim board and a table of broken boards.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <variant>
#include <vector>

#include <unistd.h>

#include "marvel/boards/board_loader.hpp"
#include "marvel/boards/schema.hpp"
#include "marvel/core/capacity.hpp"
#include "marvel/core/perf.hpp"

namespace fs = std::filesystem;
using marvel::boards::BoardConfig;
using marvel::boards::BoardError;
using marvel::boards::BoardErrorCode;

namespace {

const fs::path kSourceDir = MARVEL_SOURCE_DIR;

/// A directory under the system temp dir, removed with its contents at scope exit.
class TempDir {
 public:
  TempDir() {
    static int counter = 0;
    path_ = fs::temp_directory_path() /
            ("marvel-test-boards-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  [[nodiscard]] const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

/// Writes `text` as `<dir>/<name>/board.toml` and returns the board directory.
fs::path write_board(const fs::path& dir, const std::string& name, std::string_view text) {
  const fs::path board_dir = dir / name;
  fs::create_directories(board_dir);
  std::ofstream(board_dir / "board.toml", std::ios::binary) << text;
  return board_dir;
}

/// 1-based number of the first line of `text` starting with `prefix`; 0 if none does.
std::uint32_t line_starting_with(std::string_view text, std::string_view prefix) {
  std::uint32_t line = 1;
  std::size_t start = 0;
  while (start <= text.size()) {
    if (text.substr(start).starts_with(prefix)) return line;
    const std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) break;
    start = end + 1;
    ++line;
  }
  return 0;
}

/// A complete, valid board; every broken board below is this with one defect.
constexpr std::string_view kValidBoard = R"toml([board]
name = "test"
description = "a valid board the broken ones are made from"

[rig]
image_width_px = 288
image_height_px = 227
pixel_width_mm = 0.0276
pixel_height_mm = 0.0268
focal_length_mm = 8.5
baseline_in = 4.0
camera_height_in = 44.625
left_centre_x_px = 158.415
left_centre_y_px = 112.75
right_centre_x_px = 152.915
right_centre_y_px = 111.585

[rig.capture]
width_px = 576
height_px = 454
averaging = 2

[acquisition]
mode = "turntable"
views = 8
step_angle_deg = 45.0
speed_deg_per_s = 30.0
angle_accuracy_deg = 2.0

[grid]
size_ft = 1.0

[capacity]
profile = "thesis-288x227"

[budgets_ms]
matching = 25.0

[devices.camera]
kind = "replay"

[devices.turntable]
kind = "replay"

[devices.odometry]
kind = "none"

[devices.storage]
kind = "file"
directory = "store"

[devices.console]
kind = "stdio"

[devices.sequence]
directory = "seq"
)toml";

struct Edit {
  std::string_view find;
  std::string_view replace;
};

/// Applies each edit to its first match; fails the test if a `find` text is absent.
std::string edited(std::string_view text, const std::vector<Edit>& edits) {
  std::string out(text);
  for (const Edit& edit : edits) {
    const std::size_t at = out.find(edit.find);
    REQUIRE(at != std::string::npos);
    out.replace(at, edit.find.size(), edit.replace);
  }
  return out;
}

struct BrokenBoard {
  std::string_view name;
  std::vector<Edit> edits;
  BoardErrorCode code;
  std::string_view key;          ///< Dotted key the error must name ("" for parse errors).
  std::string_view line_prefix;  ///< The reported line is the first one starting with this.
};

/// Each broken board fails to load with its code, at its line, naming its key, in the
/// documented format (one section per case).
void check_broken_boards(const std::vector<BrokenBoard>& cases) {
  TempDir tmp;
  int index = 0;
  for (const BrokenBoard& c : cases) {
    DYNAMIC_SECTION(c.name) {
      const std::string text = edited(kValidBoard, c.edits);
      const fs::path dir = write_board(tmp.path(), "case" + std::to_string(index), text);
      const std::uint32_t expected_line = line_starting_with(text, c.line_prefix);
      REQUIRE(expected_line != 0);

      const auto board = marvel::boards::load_board(dir);
      REQUIRE_FALSE(board.has_value());
      const BoardError& error = board.error();
      const std::string description = error.describe();
      INFO(description);
      CHECK(error.code == c.code);
      CHECK(error.line == expected_line);
      CHECK(error.column >= 1);
      CHECK(error.key == c.key);
      CHECK(error.file == (dir / "board.toml").string());
      const std::string where =
          (dir / "board.toml").string() + ":" + std::to_string(expected_line) + ":";
      CHECK(description.starts_with(where));
      if (!c.key.empty()) CHECK(description.find(std::string(c.key) + ": ") != std::string::npos);
      CHECK(description.find(std::string(marvel::boards::phrase(c.code))) != std::string::npos);
      CHECK_FALSE(error.message.empty());
    }
    ++index;
  }
}

}  // namespace

TEST_CASE("the shipped host-sim board has the thesis rig", "[boards]") {
  const fs::path dir = kSourceDir / "boards" / "host-sim";
  const auto board = marvel::boards::load_board(dir);
  INFO((board ? std::string() : board.error().describe()));
  REQUIRE(board.has_value());

  // Thesis figures (Section 2.3.2 and 2.4), converted here rather than copied from the file.
  const double mm_per_inch = 25.4;
  const int full_width_px = 576;
  const int full_height_px = 454;
  const int averaging = 2;
  const double full_pixel_width_mm = 0.0138;
  const double full_pixel_height_mm = 0.0134;
  const auto to_half = [&](double u) { return (u - 0.5 * (averaging - 1)) / averaging; };

  CHECK(board->board.name == "host-sim");
  CHECK_FALSE(board->board.description.empty());
  CHECK(board->file == dir / "board.toml");
  const marvel::core::StereoRig& rig = board->rig;
  CHECK(rig.image.width == full_width_px / averaging);
  CHECK(rig.image.height == full_height_px / averaging);
  CHECK(rig.pixel_width_mm == Approx(full_pixel_width_mm * averaging).epsilon(1e-12));
  CHECK(rig.pixel_height_mm == Approx(full_pixel_height_mm * averaging).epsilon(1e-12));
  CHECK(rig.focal_length_mm == Approx(8.5).epsilon(1e-12));
  CHECK(rig.baseline_mm == Approx(4.0 * mm_per_inch).epsilon(1e-12));
  CHECK(rig.camera_height_mm == Approx((44.0 + 5.0 / 8.0) * mm_per_inch).epsilon(1e-12));
  CHECK(rig.left_centre.x_px == Approx(to_half(317.33)).epsilon(1e-12));
  CHECK(rig.left_centre.y_px == Approx(to_half(226.00)).epsilon(1e-12));
  CHECK(rig.right_centre.x_px == Approx(to_half(306.33)).epsilon(1e-12));
  CHECK(rig.right_centre.y_px == Approx(to_half(223.67)).epsilon(1e-12));
  CHECK(rig.left_centre.x_px == Approx((317.33 - 0.5) / 2).epsilon(1e-12));

  REQUIRE(board->capture.has_value());
  CHECK(board->capture->sensor == marvel::core::ImageSize{full_width_px, full_height_px});
  CHECK(board->capture->averaging == averaging);

  // 2.3.5: eight views at 45 degrees on a turntable; better than 2 degrees with a stepper.
  CHECK(board->acquisition.mode == marvel::boards::AcquisitionMode::turntable);
  CHECK(board->acquisition.views == 8);
  CHECK(board->acquisition.step_angle_deg == Approx(360.0 / 8));
  CHECK(board->acquisition.angle_accuracy_deg <= 2.0);
  CHECK(board->acquisition.speed_deg_per_s > 0.0);
  // 4.3: one-foot grid.
  CHECK(board->grid.size_ft == 1.0);
  CHECK(board->grid.size_mm() == Approx(12 * mm_per_inch));

  REQUIRE(board->capacity != nullptr);
  CHECK(board->capacity == &marvel::core::profiles::thesis_288x227);

  for (std::size_t i = 0; i < marvel::core::kStageCount; ++i) {
    INFO(marvel::core::kStageNames[i]);
    CHECK(board->budgets.budget_ns[i] > 0);
  }
  CHECK(board->budgets.of(marvel::core::Stage::matching) == 25'000'000);

  const auto& dev = board->devices;
  CHECK(std::holds_alternative<marvel::boards::ReplayCamera>(dev.camera));
  CHECK(std::holds_alternative<marvel::boards::ReplayTurntable>(dev.turntable));
  CHECK(std::holds_alternative<marvel::boards::ReplayOdometry>(dev.odometry));
  CHECK(std::holds_alternative<marvel::boards::StdioConsole>(dev.console));
  REQUIRE(std::holds_alternative<marvel::boards::FileStorageConfig>(dev.storage));
  // Relative paths resolve against the board directory.
  CHECK(std::get<marvel::boards::FileStorageConfig>(dev.storage).directory ==
        (dir / "../../var/host-sim").lexically_normal());
  REQUIRE(dev.sequence.has_value());
  CHECK(dev.sequence->directory == (dir / "../../var/sequences/tour").lexically_normal());
  CHECK(marvel::boards::kind_of(dev.camera) == "replay");
}

TEST_CASE("the valid base board loads, paths resolve against the board directory", "[boards]") {
  TempDir tmp;
  const fs::path dir = write_board(tmp.path(), "valid", kValidBoard);
  const auto board = marvel::boards::load_board(dir);
  INFO((board ? std::string() : board.error().describe()));
  REQUIRE(board.has_value());
  CHECK(board->board.name == "test");
  CHECK(std::get<marvel::boards::FileStorageConfig>(board->devices.storage).directory ==
        dir / "store");
  CHECK(board->devices.sequence->directory == dir / "seq");
  // Only matching has a budget in the base board; the others are 0 (no budget).
  CHECK(board->budgets.of(marvel::core::Stage::matching) == 25'000'000);
  CHECK(board->budgets.of(marvel::core::Stage::edges) == 0);
  marvel::core::PerfCounters counters;
  board->budgets.apply_to(counters);
  CHECK(counters.stats(marvel::core::Stage::matching).budget_ns == 25'000'000);
  counters.record(marvel::core::Stage::matching, 30'000'000);
  CHECK(counters.total_overruns() == 1);
}

TEST_CASE("broken boards name the code, file, line and key", "[boards]") {
  const std::vector<BrokenBoard> cases{
      {"unknown top-level key",
       {{"[board]", "colour = \"red\"\n[board]"}},
       BoardErrorCode::unknown_key,
       "colour",
       "colour"},
      {"unknown top-level table",
       {{"[grid]", "[motors]\nx = 1\n\n[grid]"}},
       BoardErrorCode::unknown_key,
       "motors",
       "[motors]"},
      {"unknown nested key",
       {{"focal_length_mm = 8.5", "focal_length_mm = 8.5\nfocal_len_mm = 8.5"}},
       BoardErrorCode::unknown_key,
       "rig.focal_len_mm",
       "focal_len_mm"},
      {"unknown key in a nested table",
       {{"averaging = 2", "averaging = 2\nbinning = 2"}},
       BoardErrorCode::unknown_key,
       "rig.capture.binning",
       "binning"},
      {"unknown stage budget",
       {{"matching = 25.0", "matching = 25.0\nstereo = 10.0"}},
       BoardErrorCode::unknown_key,
       "budgets_ms.stereo",
       "stereo"},
      {"unknown device table",
       {{"[devices.sequence]", "[devices.lidar]\nkind = \"x\"\n\n[devices.sequence]"}},
       BoardErrorCode::unknown_key,
       "devices.lidar",
       "[devices.lidar]"},
      {"key not allowed for the device kind",
       {{"kind = \"replay\"", "kind = \"replay\"\nleft = \"/dev/video0\""}},
       BoardErrorCode::unknown_key,
       "devices.camera.left",
       "left ="},
      {"string for a number",
       {{"focal_length_mm = 8.5", "focal_length_mm = \"8.5\""}},
       BoardErrorCode::wrong_type,
       "rig.focal_length_mm",
       "focal_length_mm"},
      {"float for an integer",
       {{"views = 8", "views = 8.0"}},
       BoardErrorCode::wrong_type,
       "acquisition.views",
       "views"},
      {"value for a table",
       {{"[devices.console]\nkind = \"stdio\"", "[devices]\nconsole = \"stdio\""}},
       BoardErrorCode::wrong_type,
       "devices.console",
       "console ="},
      {"number for a device kind",
       {{"kind = \"stdio\"", "kind = 1"}},
       BoardErrorCode::wrong_type,
       "devices.console.kind",
       "kind = 1"},
      {"missing required key",
       {{"focal_length_mm = 8.5\n", ""}},
       BoardErrorCode::missing_key,
       "rig.focal_length_mm",
       "[rig]"},
      {"missing required table",
       {{"[grid]\nsize_ft = 1.0\n", ""}},
       BoardErrorCode::missing_key,
       "grid",
       "[board]"},
      {"missing device kind",
       {{"[devices.console]\nkind = \"stdio\"", "[devices.console]"}},
       BoardErrorCode::missing_key,
       "devices.console.kind",
       "[devices.console]"},
      {"missing key of a device kind",
       {{"[devices.camera]\nkind = \"replay\"",
         "[devices.camera]\nkind = \"v4l2\"\nleft = \"/dev/video0\"\nright = \"/dev/video1\""}},
       BoardErrorCode::missing_key,
       "devices.camera.pixel_format",
       "[devices.camera]"},
      {"negative focal length",
       {{"focal_length_mm = 8.5", "focal_length_mm = -8.5"}},
       BoardErrorCode::out_of_range,
       "rig.focal_length_mm",
       "focal_length_mm"},
      {"NaN focal length",
       {{"focal_length_mm = 8.5", "focal_length_mm = nan"}},
       BoardErrorCode::out_of_range,
       "rig.focal_length_mm",
       "focal_length_mm"},
      {"zero views",
       {{"views = 8", "views = 0"}},
       BoardErrorCode::out_of_range,
       "acquisition.views",
       "views"},
      {"grid size 0",
       {{"size_ft = 1.0", "size_ft = 0"}},
       BoardErrorCode::out_of_range,
       "grid.size_ft",
       "size_ft"},
      {"grid size 5 ft",
       {{"size_ft = 1.0", "size_ft = 5.0"}},
       BoardErrorCode::out_of_range,
       "grid.size_ft",
       "size_ft"},
      {"zero budget",
       {{"matching = 25.0", "matching = 0"}},
       BoardErrorCode::out_of_range,
       "budgets_ms.matching",
       "matching"},
      {"empty board name",
       {{"name = \"test\"", "name = \"\""}},
       BoardErrorCode::out_of_range,
       "board.name",
       "name"},
      {"unknown acquisition mode",
       {{"mode = \"turntable\"", "mode = \"spin\""}},
       BoardErrorCode::invalid_value,
       "acquisition.mode",
       "mode"},
      {"unknown capacity profile",
       {{"profile = \"thesis-288x227\"", "profile = \"thesis-999x999\""}},
       BoardErrorCode::invalid_value,
       "capacity.profile",
       "profile"},
      {"unknown device kind",
       {{"kind = \"replay\"", "kind = \"usb\""}},
       BoardErrorCode::invalid_value,
       "devices.camera.kind",
       "kind = \"usb\""},
      {"relative video node",
       {{"[devices.camera]\nkind = \"replay\"",
         "[devices.camera]\nkind = \"v4l2\"\nleft = \"video0\"\nright = \"/dev/video1\"\n"
         "pixel_format = \"GREY\""}},
       BoardErrorCode::invalid_value,
       "devices.camera.left",
       "left ="},
      {"image larger than the capacity profile",
       {{"image_width_px = 288", "image_width_px = 640"}, {"width_px = 576", "width_px = 1280"}},
       BoardErrorCode::inconsistent,
       "rig.image_width_px",
       "image_width_px"},
      {"more views than the capacity profile",
       {{"views = 8", "views = 20"}, {"step_angle_deg = 45.0", "step_angle_deg = 18.0"}},
       BoardErrorCode::inconsistent,
       "acquisition.views",
       "views"},
      {"views do not cover 360 degrees",
       {{"step_angle_deg = 45.0", "step_angle_deg = 40.0"}},
       BoardErrorCode::inconsistent,
       "acquisition.step_angle_deg",
       "step_angle_deg"},
      {"capture size is not image size x averaging",
       {{"averaging = 2", "averaging = 3"}},
       BoardErrorCode::inconsistent,
       "rig.capture.width_px",
       "width_px"},
      {"image centre outside the image",
       {{"left_centre_x_px = 158.415", "left_centre_x_px = 300.0"}},
       BoardErrorCode::inconsistent,
       "rig.left_centre_x_px",
       "left_centre_x_px"},
      {"replay devices without a sequence",
       {{"[devices.sequence]\ndirectory = \"seq\"\n", ""}},
       BoardErrorCode::inconsistent,
       "devices.sequence",
       "[devices.camera]"},
      {"same node for both cameras",
       {{"[devices.camera]\nkind = \"replay\"",
         "[devices.camera]\nkind = \"v4l2\"\nleft = \"/dev/video0\"\nright = \"/dev/video0\"\n"
         "pixel_format = \"GREY\""}},
       BoardErrorCode::inconsistent,
       "devices.camera.right",
       "right ="},
      {"device naming an undefined bus",
       {{"[devices.turntable]\nkind = \"replay\"",
         "[buses.can0]\nkind = \"socketcan\"\ninterface = \"can0\"\n\n"
         "[devices.turntable]\nkind = \"mks-can\"\nbus = \"can1\"\nnode_id = 1"}},
       BoardErrorCode::inconsistent,
       "devices.turntable.bus",
       "bus = \"can1\""},
      {"CAN console naming an undefined bus",
       {{"[devices.console]\nkind = \"stdio\"",
         "[devices.console]\nkind = \"can\"\nbus = \"can0\"\ntx_id = 0x7E8\nrx_id = 0x7E0"}},
       BoardErrorCode::inconsistent,
       "devices.console.bus",
       "bus = \"can0\""},
      {"CAN console sending and listening on one id",
       {{"[devices.console]\nkind = \"stdio\"",
         "[buses.can0]\nkind = \"socketcan\"\ninterface = \"can0\"\n\n[devices.console]\n"
         "kind = \"can\"\nbus = \"can0\"\ntx_id = 0x7E0\nrx_id = 0x7E0"}},
       BoardErrorCode::inconsistent,
       "devices.console.rx_id",
       "rx_id ="},
      {"CAN console listening on the turntable's id",
       {{"[devices.console]\nkind = \"stdio\"",
         "[buses.can0]\nkind = \"socketcan\"\ninterface = \"can0\"\n\n[devices.console]\n"
         "kind = \"can\"\nbus = \"can0\"\ntx_id = 0x7E8\nrx_id = 1"},
        {"[devices.turntable]\nkind = \"replay\"",
         "[devices.turntable]\nkind = \"mks-can\"\nbus = \"can0\"\nnode_id = 1"}},
       BoardErrorCode::inconsistent,
       "devices.console.rx_id",
       "rx_id ="},
      {"CAN console sending on an odometry node's CANSimple ids",
       {{"[devices.console]\nkind = \"stdio\"",
         "[buses.can0]\nkind = \"socketcan\"\ninterface = \"can0\"\n\n[devices.console]\n"
         "kind = \"can\"\nbus = \"can0\"\ntx_id = 0x41\nrx_id = 0x7E0"},
        {"[devices.odometry]\nkind = \"none\"",
         "[devices.odometry]\nkind = \"odrive-can\"\nbus = \"can0\"\nleft_node = 2\n"
         "right_node = 3\nwheel_radius_m = 0.08\nwheel_base_m = 0.4"}},
       BoardErrorCode::inconsistent,
       "devices.console.tx_id",
       "tx_id ="},
      {"device naming a bus when none is defined",
       {{"[devices.odometry]\nkind = \"none\"",
         "[devices.odometry]\nkind = \"odrive-can\"\nbus = \"can0\"\nleft_node = 0\n"
         "right_node = 1\nwheel_radius_m = 0.08\nwheel_base_m = 0.4"}},
       BoardErrorCode::inconsistent,
       "devices.odometry.bus",
       "bus = \"can0\""},
      {"mks-can turntable without its node id",
       {{"[devices.turntable]\nkind = \"replay\"",
         "[devices.turntable]\nkind = \"mks-can\"\nbus = \"can0\""}},
       BoardErrorCode::missing_key,
       "devices.turntable.node_id",
       "[devices.turntable]"},
      {"gpio-stepdir turntable without its home line",
       {{"[devices.turntable]\nkind = \"replay\"",
         "[devices.turntable]\nkind = \"gpio-stepdir\"\nchip = \"gpiochip0\"\n"
         "step_line = \"S\"\ndir_line = \"D\"\nsteps_per_rev = 3200"}},
       BoardErrorCode::missing_key,
       "devices.turntable.home_line",
       "[devices.turntable]"},
      {"the old interface key of mks-can",
       {{"[devices.turntable]\nkind = \"replay\"",
         "[devices.turntable]\nkind = \"mks-can\"\ninterface = \"can0\"\nnode_id = 1"}},
       BoardErrorCode::unknown_key,
       "devices.turntable.interface",
       "interface ="},
      {"a boolean key given a string",
       {{"[devices.turntable]\nkind = \"replay\"",
         "[devices.turntable]\nkind = \"gpio-stepdir\"\nchip = \"gpiochip0\"\n"
         "step_line = \"S\"\ndir_line = \"D\"\nhome_line = \"H\"\nsteps_per_rev = 3200\n"
         "home_active_low = \"yes\""}},
       BoardErrorCode::wrong_type,
       "devices.turntable.home_active_low",
       "home_active_low"},
      {"a bus of an unknown kind",
       {{"[devices.camera]", "[buses.can0]\nkind = \"usb\"\n\n[devices.camera]"}},
       BoardErrorCode::invalid_value,
       "buses.can0.kind",
       "kind = \"usb\""},
      {"a socketcan bus without its interface",
       {{"[devices.camera]", "[buses.can0]\nkind = \"socketcan\"\n\n[devices.camera]"}},
       BoardErrorCode::missing_key,
       "buses.can0.interface",
       "[buses.can0]"},
      {"an slcan bus on a relative tty",
       {{"[devices.camera]", "[buses.a]\nkind = \"slcan\"\ntty = \"ttyACM0\"\n\n[devices.camera]"}},
       BoardErrorCode::invalid_value,
       "buses.a.tty",
       "tty ="},
      {"an slcan bitrate that is not a LAWICEL rate",
       {{"[devices.camera]",
         "[buses.a]\nkind = \"slcan\"\ntty = \"/dev/ttyACM0\"\nbitrate = 400000\n\n"
         "[devices.camera]"}},
       BoardErrorCode::inconsistent,
       "buses.a.bitrate",
       "bitrate ="},
      {"a bus name with a space",
       {{"[devices.camera]", "[buses.\"can 0\"]\nkind = \"loopback\"\n\n[devices.camera]"}},
       BoardErrorCode::invalid_value,
       "buses.can 0",
       "[buses."},
      {"MKS id colliding with an ODrive node's CANSimple ids",
       {{"[devices.turntable]\nkind = \"replay\"",
         "[buses.can0]\nkind = \"socketcan\"\ninterface = \"can0\"\n\n"
         "[devices.turntable]\nkind = \"mks-can\"\nbus = \"can0\"\nnode_id = 33"},
        {"[devices.odometry]\nkind = \"none\"",
         "[devices.odometry]\nkind = \"odrive-can\"\nbus = \"can0\"\nleft_node = 0\n"
         "right_node = 1\nwheel_radius_m = 0.08\nwheel_base_m = 0.4"}},
       BoardErrorCode::inconsistent,
       "devices.turntable.node_id",
       "node_id = 33"},
      {"an odometry sign of 0",
       {{"[devices.odometry]\nkind = \"none\"",
         "[buses.can0]\nkind = \"loopback\"\n\n"
         "[devices.odometry]\nkind = \"odrive-can\"\nbus = \"can0\"\nleft_node = 0\n"
         "right_node = 1\nwheel_radius_m = 0.08\nwheel_base_m = 0.4\nleft_sign = 0"}},
       BoardErrorCode::inconsistent,
       "devices.odometry.left_sign",
       "left_sign"},
      {"a camera selector with an unknown term",
       {{"[devices.camera]\nkind = \"replay\"",
         "[devices.camera]\nkind = \"v4l2\"\nleft = \"name=vivid\"\nright = \"/dev/video1\"\n"
         "pixel_format = \"YUYV\""}},
       BoardErrorCode::invalid_value,
       "devices.camera.left",
       "left ="},
      {"a camera capture smaller than the averaged region",
       {{"[devices.camera]\nkind = \"replay\"",
         "[devices.camera]\nkind = \"v4l2\"\nleft = \"/dev/video0\"\nright = \"/dev/video1\"\n"
         "pixel_format = \"YUYV\"\ncapture_width_px = 640\ncapture_height_px = 360"}},
       BoardErrorCode::inconsistent,
       "devices.camera.capture_height_px",
       "capture_height_px"},
      {"a camera buffer count out of range",
       {{"[devices.camera]\nkind = \"replay\"",
         "[devices.camera]\nkind = \"v4l2\"\nleft = \"/dev/video0\"\nright = \"/dev/video1\"\n"
         "pixel_format = \"GREY\"\nbuffers = 1"}},
       BoardErrorCode::out_of_range,
       "devices.camera.buffers",
       "buffers"},
      {"TOML syntax error",
       {{"focal_length_mm = 8.5", "focal_length_mm = "}},
       BoardErrorCode::parse_error,
       "",
       "focal_length_mm"},
      {"TOML key defined twice",
       {{"baseline_in = 4.0", "baseline_in = 4.0\nbaseline_in = 5.0"}},
       BoardErrorCode::parse_error,
       "",
       "baseline_in = 5.0"},
  };

  check_broken_boards(cases);
}

TEST_CASE("an out-of-range value is described in the documented format", "[boards]") {
  TempDir tmp;
  const std::string text = edited(kValidBoard, {{"focal_length_mm = 8.5", "focal_length_mm = 0"}});
  const fs::path dir = write_board(tmp.path(), "x", text);
  const auto board = marvel::boards::load_board(dir);
  REQUIRE_FALSE(board.has_value());
  const std::uint32_t line = line_starting_with(text, "focal_length_mm");
  CHECK(board.error().describe() == (dir / "board.toml").string() + ":" + std::to_string(line) +
                                        ":1: rig.focal_length_mm: out of range: 0 (must be > 0 "
                                        "and <= 100)");
}

TEST_CASE("the error reported is the earliest in the file", "[boards]") {
  TempDir tmp;
  // Two unknown keys: toml++ iterates tables alphabetically, so the later line comes first
  // there; the loader must still report the earlier line.
  const std::string text = edited(
      kValidBoard, {{"image_width_px = 288", "zzz_first = 1\nimage_width_px = 288"},
                    {"right_centre_y_px = 111.585", "right_centre_y_px = 111.585\naaa_second = 2"},
                    {"size_ft = 1.0", "size_ft = -1.0"}});
  const fs::path dir = write_board(tmp.path(), "two", text);
  const auto board = marvel::boards::load_board(dir);
  REQUIRE_FALSE(board.has_value());
  CHECK(board.error().key == "rig.zzz_first");
  CHECK(board.error().line == line_starting_with(text, "zzz_first"));
  // Same file, same error.
  const auto again = marvel::boards::load_board(dir);
  REQUIRE_FALSE(again.has_value());
  CHECK(again.error().describe() == board.error().describe());
}

TEST_CASE("a misspelt key is reported as unknown, not as the key it lacks", "[boards]") {
  TempDir tmp;
  const std::string text = edited(
      kValidBoard, {{"focal_length_mm = 8.5\n", ""},
                    {"camera_height_in = 44.625", "camera_height_in = 44.625\nfocal_len = 8.5"}});
  const fs::path dir = write_board(tmp.path(), "typo", text);
  const auto board = marvel::boards::load_board(dir);
  REQUIRE_FALSE(board.has_value());
  CHECK(board.error().code == BoardErrorCode::unknown_key);
  CHECK(board.error().key == "rig.focal_len");
  CHECK(board.error().line == line_starting_with(text, "focal_len ="));
}

TEST_CASE("a missing board file is file_not_found naming the path", "[boards]") {
  TempDir tmp;
  SECTION("no such directory") {
    const fs::path dir = tmp.path() / "no-such-board";
    const auto board = marvel::boards::load_board(dir);
    REQUIRE_FALSE(board.has_value());
    CHECK(board.error().code == BoardErrorCode::file_not_found);
    CHECK(board.error().line == 0);
    CHECK(board.error().describe().starts_with((dir / "board.toml").string() + ": "));
    CHECK(board.error().describe().find("file not found") != std::string::npos);
  }
  SECTION("directory without board.toml") {
    const fs::path dir = tmp.path() / "empty";
    fs::create_directories(dir);
    const auto board = marvel::boards::load_board(dir);
    REQUIRE_FALSE(board.has_value());
    CHECK(board.error().code == BoardErrorCode::file_not_found);
    CHECK(board.error().describe().find((dir / "board.toml").string()) != std::string::npos);
  }
}

TEST_CASE("hardware device kinds load into their typed settings", "[boards]") {
  TempDir tmp;
  const std::string text = edited(
      kValidBoard,
      {{"[devices.camera]\nkind = \"replay\"",
        "[devices.camera]\nkind = \"v4l2\"\nleft = \"/dev/video0\"\nright = \"/dev/video2\"\n"
        "pixel_format = \"YUYV\""},
       {"[devices.turntable]\nkind = \"replay\"",
        "[devices.turntable]\nkind = \"gpio-stepdir\"\nchip = \"gpiochip0\"\n"
        "step_line = \"TT_STEP\"\ndir_line = \"TT_DIR\"\nhome_line = \"TT_HOME\"\n"
        "steps_per_rev = 3200"},
       {"[devices.odometry]\nkind = \"none\"",
        "[buses.main]\nkind = \"socketcan\"\ninterface = \"can0\"\n\n"
        "[devices.odometry]\nkind = \"odrive-can\"\nbus = \"main\"\nleft_node = 1\n"
        "right_node = 2\nwheel_radius_m = 0.08\nwheel_base_m = 0.4205\nright_sign = -1"},
       {"[devices.console]\nkind = \"stdio\"",
        "[devices.console]\nkind = \"serial\"\ndevice = \"/dev/ttyS0\"\nbaud = 115200"},
       {"[devices.sequence]\ndirectory = \"seq\"\n", ""}});
  const fs::path dir = write_board(tmp.path(), "hw", text);
  const auto board = marvel::boards::load_board(dir);
  INFO((board ? std::string() : board.error().describe()));
  REQUIRE(board.has_value());
  const auto& dev = board->devices;
  const auto* camera = std::get_if<marvel::boards::V4l2Camera>(&dev.camera);
  REQUIRE(camera != nullptr);
  CHECK(camera->left == "/dev/video0");
  CHECK(camera->right == "/dev/video2");
  CHECK(camera->pixel_format == "YUYV");
  const auto* turntable = std::get_if<marvel::boards::GpioStepDirTurntable>(&dev.turntable);
  REQUIRE(turntable != nullptr);
  CHECK(turntable->chip == "gpiochip0");
  CHECK(turntable->step_line == "TT_STEP");
  CHECK(turntable->home_line == "TT_HOME");
  CHECK_FALSE(turntable->enable_line.has_value());
  CHECK(turntable->steps_per_rev == 3200);
  const auto* odometry = std::get_if<marvel::boards::OdriveCanOdometry>(&dev.odometry);
  REQUIRE(odometry != nullptr);
  CHECK(odometry->bus == "main");
  CHECK(odometry->can_interface == "can0");  // resolved from [buses.main]
  CHECK(odometry->right_node_id == 2);
  CHECK(odometry->wheel_radius_m == 0.08);
  CHECK(odometry->wheel_radius_mm == Approx(80.0));
  CHECK(odometry->track_width_mm == Approx(420.5));
  CHECK(odometry->right_sign == -1);
  CHECK_FALSE(odometry->left_sign.has_value());  // the driver's default applies
  REQUIRE(board->buses.size() == 1);
  CHECK(board->find_bus("main") != nullptr);
  CHECK(board->find_bus("other") == nullptr);
  const auto* console = std::get_if<marvel::boards::SerialConsole>(&dev.console);
  REQUIRE(console != nullptr);
  CHECK(console->baud == 115200);
  CHECK_FALSE(dev.sequence.has_value());  // no replay device, so none needed
}

TEST_CASE("a CAN console names a bus and gets its interface from it", "[boards]") {
  TempDir tmp;
  const std::string text =
      edited(kValidBoard, {{"[devices.console]\nkind = \"stdio\"",
                            "[buses.drives]\nkind = \"socketcan\"\ninterface = \"vcan0\"\n\n"
                            "[devices.console]\nkind = \"can\"\nbus = \"drives\"\ntx_id = 0x7E8\n"
                            "rx_id = 0x7E0"}});
  const fs::path dir = write_board(tmp.path(), "canconsole", text);
  const auto board = marvel::boards::load_board(dir);
  INFO((board ? std::string() : board.error().describe()));
  REQUIRE(board.has_value());
  const auto* console = std::get_if<marvel::boards::CanConsole>(&board->devices.console);
  REQUIRE(console != nullptr);
  CHECK(console->bus == "drives");
  CHECK(console->can_interface == "vcan0");
  CHECK(console->tx_id == 0x7E8);
  CHECK(console->rx_id == 0x7E0);
}

TEST_CASE("the key reference lists each key once, budgets per stage", "[boards]") {
  const auto schema = marvel::boards::board_schema();
  std::set<std::string> keys;
  for (const auto& key : schema) {
    INFO(key.key);
    CHECK(keys.insert(key.key).second);
  }
  const auto find = [&](std::string_view name) {
    return std::find_if(schema.begin(), schema.end(), [&](const auto& k) { return k.key == name; });
  };
  const auto focal = find("rig.focal_length_mm");
  REQUIRE(focal != schema.end());
  CHECK(focal->required);
  CHECK(focal->unit == "mm");
  CHECK(focal->type == marvel::boards::ValueType::number);
  CHECK_FALSE(focal->range.contains(0.0));
  CHECK(focal->range.contains(8.5));
  for (std::string_view stage : marvel::core::kStageNames) {
    const auto budget = find("budgets_ms." + std::string(stage));
    REQUIRE(budget != schema.end());
    CHECK_FALSE(budget->required);
    CHECK(budget->unit == "ms");
  }
  const auto kind = find("devices.camera.kind");
  REQUIRE(kind != schema.end());
  CHECK(kind->choices == "replay, v4l2");
  CHECK(find("devices.camera[v4l2].left") != schema.end());
  CHECK(find("capacity.profile")->choices.find("thesis-288x227") != std::string::npos);
}

TEST_CASE("the shipped robot and bench boards load with their devices", "[boards]") {
  using namespace marvel::boards;
  const auto load = [](const char* name) {
    const auto board = load_board(kSourceDir / "boards" / name);
    INFO(name << ": " << (board ? std::string() : board.error().describe()));
    REQUIRE(board.has_value());
    CHECK(board->board.name == name);
    CHECK(board->acquisition.views == 8);
    CHECK_FALSE(board->devices.sequence.has_value());
    return *board;
  };
  SECTION("can-robot: MKS turntable and ODrive odometry on one SocketCAN bus") {
    const BoardConfig b = load("can-robot");
    const auto& tt = std::get<MksCanTurntable>(b.devices.turntable);
    const auto& odo = std::get<OdriveCanOdometry>(b.devices.odometry);
    CHECK(tt.bus == odo.bus);
    CHECK(tt.can_interface == "can0");
    CHECK(tt.node_id >> 5 != odo.left_node_id);
    CHECK(tt.node_id >> 5 != odo.right_node_id);
    CHECK(std::get<SocketCanBusConfig>(b.find_bus(tt.bus)->bus).can_interface == "can0");
    CHECK(std::get<V4l2Camera>(b.devices.camera).capture_width_px == 640);
  }
  SECTION("gpio-robot: step/dir turntable with a home switch, no odometry") {
    const BoardConfig b = load("gpio-robot");
    const auto& tt = std::get<GpioStepDirTurntable>(b.devices.turntable);
    CHECK(tt.home_active_low == true);
    CHECK(tt.enable_line.has_value());
    CHECK(std::holds_alternative<NoOdometry>(b.devices.odometry));
    CHECK(b.buses.empty());
  }
  for (const char* name : {"hil-bench-can", "hil-bench-gpio"}) {
    DYNAMIC_SECTION(name << ": vivid cameras by bus_info, 1280x720 cropped to the thesis region") {
      const BoardConfig b = load(name);
      const auto& cam = std::get<V4l2Camera>(b.devices.camera);
      CHECK(cam.left.find("bus_info=platform:vivid-000") != std::string::npos);
      CHECK(cam.right.find("bus_info=platform:vivid-001") != std::string::npos);
      CHECK(cam.pixel_format == "YUYV");
      CHECK(cam.capture_width_px == 1280);
      CHECK(cam.capture_height_px == 720);
      REQUIRE(b.capture.has_value());
      CHECK(b.capture->sensor == marvel::core::ImageSize{576, 454});
      CHECK(b.capture->averaging == 2);
    }
  }
  SECTION("hil-bench-can runs on vcan0") {
    const BoardConfig b = load("hil-bench-can");
    CHECK(std::get<MksCanTurntable>(b.devices.turntable).can_interface == "vcan0");
    CHECK(std::get<OdriveCanOdometry>(b.devices.odometry).can_interface == "vcan0");
  }
  SECTION("can-robot-turning: the ODrive drive base turns the robot through 18 views") {
    const auto board = load_board(kSourceDir / "boards" / "can-robot-turning");
    INFO((board ? std::string() : board.error().describe()));
    REQUIRE(board.has_value());
    const BoardConfig& b = *board;
    CHECK(b.board.name == "can-robot-turning");
    CHECK(b.acquisition.mode == AcquisitionMode::robot_turning);
    CHECK(b.acquisition.views == 18);
    CHECK(b.acquisition.step_angle_deg == 20.0);
    CHECK_FALSE(b.devices.sequence.has_value());
    const auto& tt = std::get<OdriveSpinTurntable>(b.devices.turntable);
    const auto& odo = std::get<OdriveCanOdometry>(b.devices.odometry);
    CHECK(tt.bus == odo.bus);
    CHECK(tt.can_interface == "can0");
    CHECK(tt.direction == "ccw");
    CHECK(tt.tolerance_deg == 0.5);
    CHECK_FALSE(tt.spin_rate_deg_per_s.has_value());  // acquisition.speed_deg_per_s
    CHECK(tt.heartbeat_timeout_s == 0.5);  // set to the driver's defaults, documented in place
    CHECK(tt.closed_loop_grace_s == 0.5);
    CHECK(odo.right_sign == -1);
    CHECK(std::get<V4l2Camera>(b.devices.camera).capture_width_px == 640);
  }
  SECTION("hil-bench-gpio names gpio-sim lines") {
    const BoardConfig b = load("hil-bench-gpio");
    const auto& tt = std::get<GpioStepDirTurntable>(b.devices.turntable);
    CHECK(tt.step_line == "TT_STEP");
    CHECK(tt.home_line == "TT_HOME");
  }
}

TEST_CASE("the key reference lists buses and the new device keys", "[boards]") {
  const auto schema = marvel::boards::board_schema();
  const auto find = [&](std::string_view name) {
    return std::find_if(schema.begin(), schema.end(), [&](const auto& k) { return k.key == name; });
  };
  REQUIRE(find("buses.<name>.kind") != schema.end());
  CHECK(find("buses.<name>.kind")->choices == "socketcan, slcan, loopback");
  CHECK(find("buses.<name>[socketcan].interface") != schema.end());
  CHECK(find("buses.<name>[slcan].tty")->required);
  const auto home = find("devices.turntable[gpio-stepdir].home_active_low");
  REQUIRE(home != schema.end());
  CHECK(home->type == marvel::boards::ValueType::boolean);
  CHECK_FALSE(home->required);
  CHECK(find("devices.turntable[mks-can].bus")->required);
  CHECK(find("devices.odometry[odrive-can].wheel_base_m")->unit == "m");
  CHECK(find("devices.camera[v4l2].capture_width_px") != schema.end());
}

namespace {

/// kValidBoard as a robot turning in place on its ODrive drive base (odrive-spin).
std::vector<Edit> spin_board_edits() {
  return {{"mode = \"turntable\"\nviews = 8\nstep_angle_deg = 45.0",
           "mode = \"robot-turning\"\nviews = 18\nstep_angle_deg = 20.0"},
          {"[devices.turntable]\nkind = \"replay\"",
           "[buses.can0]\nkind = \"socketcan\"\ninterface = \"can0\"\n\n"
           "[buses.other]\nkind = \"loopback\"\n\n"
           "[devices.turntable]\nkind = \"odrive-spin\"\nbus = \"can0\"\ntolerance_deg = 0.5\n"
           "min_rate_deg_per_s = 2.0\nmove_timeout_s = 15.0"},
          {"[devices.odometry]\nkind = \"none\"",
           "[devices.odometry]\nkind = \"odrive-can\"\nbus = \"can0\"\nleft_node = 0\n"
           "right_node = 1\nwheel_radius_m = 0.08\nwheel_base_m = 0.4\nright_sign = -1"}};
}

std::vector<Edit> with(std::vector<Edit> edits, const std::vector<Edit>& more) {
  edits.insert(edits.end(), more.begin(), more.end());
  return edits;
}

}  // namespace

TEST_CASE("an odrive-spin turntable loads with the odometry it drives", "[boards]") {
  TempDir tmp;
  const std::string text = edited(kValidBoard, spin_board_edits());
  const fs::path dir = write_board(tmp.path(), "spin", text);
  const auto board = marvel::boards::load_board(dir);
  INFO((board ? std::string() : board.error().describe()));
  REQUIRE(board.has_value());
  const auto* spin = std::get_if<marvel::boards::OdriveSpinTurntable>(&board->devices.turntable);
  REQUIRE(spin != nullptr);
  CHECK(spin->bus == "can0");
  CHECK(spin->can_interface == "can0");
  CHECK(spin->tolerance_deg == 0.5);
  CHECK(spin->min_rate_deg_per_s == 2.0);
  CHECK(spin->move_timeout_s == 15.0);
  CHECK_FALSE(spin->spin_rate_deg_per_s.has_value());  // acquisition.speed_deg_per_s
  CHECK_FALSE(spin->direction.has_value());            // ccw
  CHECK(board->acquisition.mode == marvel::boards::AcquisitionMode::robot_turning);
  const auto schema = marvel::boards::board_schema();
  const auto find = [&](std::string_view name) {
    return std::find_if(schema.begin(), schema.end(), [&](const auto& k) { return k.key == name; });
  };
  CHECK(find("devices.turntable.kind")->choices.find("odrive-spin") != std::string::npos);
  REQUIRE(find("devices.turntable[odrive-spin].bus") != schema.end());
  CHECK(find("devices.turntable[odrive-spin].bus")->required);
  CHECK(find("devices.turntable[odrive-spin].direction")->choices == "ccw, cw");
  CHECK(find("devices.turntable[odrive-spin].spin_rate_deg_per_s")->unit == "deg/s");
  CHECK_FALSE(find("devices.turntable[odrive-spin].tolerance_deg")->required);
}

TEST_CASE("odrive-spin inconsistencies name the code, file, line and key", "[boards]") {
  const std::vector<BrokenBoard> cases{
      {"odrive-spin without the odrive-can odometry",
       with(spin_board_edits(), {{"kind = \"odrive-can\"", "kind = \"none\""},
                                 {"bus = \"can0\"\nleft_node = 0\nright_node = 1\n"
                                  "wheel_radius_m = 0.08\nwheel_base_m = 0.4\nright_sign = -1",
                                  ""}}),
       BoardErrorCode::inconsistent, "devices.odometry.kind", "[devices.odometry]"},
      {"odrive-spin on another bus than the odometry",
       with(spin_board_edits(), {{"kind = \"odrive-spin\"\nbus = \"can0\"",
                                  "kind = \"odrive-spin\"\nbus = \"other\""}}),
       BoardErrorCode::inconsistent, "devices.turntable.bus", "bus = \"other\""},
      {"odrive-spin on an undefined bus",
       with(spin_board_edits(),
            {{"kind = \"odrive-spin\"\nbus = \"can0\"", "kind = \"odrive-spin\"\nbus = \"can9\""}}),
       BoardErrorCode::inconsistent, "devices.turntable.bus", "bus = \"can9\""},
      {"odrive-spin in turntable mode",
       with(spin_board_edits(), {{"mode = \"robot-turning\"", "mode = \"turntable\""}}),
       BoardErrorCode::inconsistent, "acquisition.mode", "mode ="},
      {"odrive-spin minimum rate above the spin rate",
       with(spin_board_edits(), {{"min_rate_deg_per_s = 2.0", "min_rate_deg_per_s = 40.0"}}),
       BoardErrorCode::inconsistent, "devices.turntable.min_rate_deg_per_s", "min_rate_deg_per_s"},
      {"odrive-spin slow-down band narrower than the tolerance",
       with(spin_board_edits(), {{"tolerance_deg = 0.5",
                                  "tolerance_deg = 2.0\n"
                                  "slowdown_band_deg = 1.0"}}),
       BoardErrorCode::inconsistent, "devices.turntable.slowdown_band_deg", "slowdown_band_deg"},
      {"odrive-spin repeats no odometry key",
       with(spin_board_edits(), {{"tolerance_deg = 0.5", "wheel_radius_m = 0.08"}}),
       BoardErrorCode::unknown_key, "devices.turntable.wheel_radius_m",
       "wheel_radius_m = 0.08\nmin_rate"},
      {"odrive-spin direction not ccw or cw",
       with(spin_board_edits(), {{"tolerance_deg = 0.5", "direction = \"left\""}}),
       BoardErrorCode::invalid_value, "devices.turntable.direction", "direction ="},
  };
  check_broken_boards(cases);
}

TEST_CASE("odrive-spin heartbeat watch keys load, are optional and are range-checked", "[boards]") {
  const auto load_spin = [](const std::vector<Edit>& more) {
    TempDir tmp;
    const fs::path dir =
        write_board(tmp.path(), "spin", edited(kValidBoard, with(spin_board_edits(), more)));
    auto board = marvel::boards::load_board(dir);
    INFO((board ? std::string() : board.error().describe()));
    REQUIRE(board.has_value());
    const auto* spin = std::get_if<marvel::boards::OdriveSpinTurntable>(&board->devices.turntable);
    REQUIRE(spin != nullptr);
    return *spin;
  };
  SECTION("both keys set: the board carries their values") {
    const auto spin = load_spin({{"move_timeout_s = 15.0",
                                  "move_timeout_s = 15.0\nheartbeat_timeout_s = 2.0\n"
                                  "closed_loop_grace_s = 1.5"}});
    CHECK(spin.heartbeat_timeout_s == 2.0);
    CHECK(spin.closed_loop_grace_s == 1.5);
  }
  SECTION("absent: left to the driver's defaults") {
    const auto spin = load_spin({});
    CHECK_FALSE(spin.heartbeat_timeout_s.has_value());
    CHECK_FALSE(spin.closed_loop_grace_s.has_value());
  }
  SECTION("the range ends are allowed: 0 turns the silence check off, 60 is the longest") {
    const auto off = load_spin({{"move_timeout_s = 15.0",
                                 "move_timeout_s = 15.0\nheartbeat_timeout_s = 0\n"
                                 "closed_loop_grace_s = 0.0"}});
    CHECK(off.heartbeat_timeout_s == 0.0);
    CHECK(off.closed_loop_grace_s == 0.0);
    const auto longest = load_spin({{"move_timeout_s = 15.0",
                                     "move_timeout_s = 15.0\nheartbeat_timeout_s = 60\n"
                                     "closed_loop_grace_s = 60.0"}});
    CHECK(longest.heartbeat_timeout_s == 60.0);
    CHECK(longest.closed_loop_grace_s == 60.0);
  }
  SECTION("the key reference lists them, optional, in seconds, 0 to 60") {
    const auto schema = marvel::boards::board_schema();
    for (const std::string_view key : {"devices.turntable[odrive-spin].heartbeat_timeout_s",
                                       "devices.turntable[odrive-spin].closed_loop_grace_s"}) {
      INFO(key);
      const auto it =
          std::find_if(schema.begin(), schema.end(), [&](const auto& k) { return k.key == key; });
      REQUIRE(it != schema.end());
      CHECK_FALSE(it->required);
      CHECK(it->type == marvel::boards::ValueType::number);
      CHECK(it->unit == "s");
      CHECK(it->range.contains(0.0));
      CHECK(it->range.contains(60.0));
      CHECK_FALSE(it->range.contains(-0.001));
      CHECK_FALSE(it->range.contains(60.001));
      CHECK_FALSE(it->doc.empty());
    }
  }
}

TEST_CASE("odrive-spin heartbeat watch keys out of range name the file, line and key", "[boards]") {
  const auto set = [](std::string_view keys) {
    return with(spin_board_edits(), {{"move_timeout_s = 15.0", keys}});
  };
  const std::vector<BrokenBoard> cases{
      {"heartbeat_timeout_s negative", set("move_timeout_s = 15.0\nheartbeat_timeout_s = -1.0"),
       BoardErrorCode::out_of_range, "devices.turntable.heartbeat_timeout_s",
       "heartbeat_timeout_s"},
      {"heartbeat_timeout_s above 60 s", set("move_timeout_s = 15.0\nheartbeat_timeout_s = 61"),
       BoardErrorCode::out_of_range, "devices.turntable.heartbeat_timeout_s",
       "heartbeat_timeout_s"},
      {"closed_loop_grace_s negative", set("move_timeout_s = 15.0\nclosed_loop_grace_s = -1"),
       BoardErrorCode::out_of_range, "devices.turntable.closed_loop_grace_s",
       "closed_loop_grace_s"},
      {"closed_loop_grace_s above 60 s",
       set("move_timeout_s = 15.0\nheartbeat_timeout_s = 1.0\nclosed_loop_grace_s = 61.0"),
       BoardErrorCode::out_of_range, "devices.turntable.closed_loop_grace_s",
       "closed_loop_grace_s"},
      {"heartbeat_timeout_s not a number",
       set("move_timeout_s = 15.0\nheartbeat_timeout_s = \"0.5\""), BoardErrorCode::wrong_type,
       "devices.turntable.heartbeat_timeout_s", "heartbeat_timeout_s"},
  };
  check_broken_boards(cases);
  SECTION("the message gives the value and the range") {
    TempDir tmp;
    const std::string text =
        edited(kValidBoard, set("move_timeout_s = 15.0\nheartbeat_timeout_s = 61"));
    const fs::path dir = write_board(tmp.path(), "range", text);
    const auto board = marvel::boards::load_board(dir);
    REQUIRE_FALSE(board.has_value());
    std::string expected = (dir / "board.toml").string();
    expected += ":";
    expected += std::to_string(line_starting_with(text, "heartbeat_timeout_s"));
    expected +=
        ":1: devices.turntable.heartbeat_timeout_s: out of range: 61 (must be >= 0 and <= 60)";
    CHECK(board.error().describe() == expected);
  }
}
