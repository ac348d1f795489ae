// Unit tests of the firmware's device factory: board keys mapped onto the driver configs, and
// one error per device naming its board key.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <filesystem>
#include <string>
#include <variant>

#include "devices.hpp"
#include "marvel/boards/board_loader.hpp"
#include "marvel/drivers/can/odrive_spin_turntable.hpp"
#include "marvel/sim/sim_clock.hpp"
#include "synthetic_sequence.hpp"

namespace fs = std::filesystem;
using namespace marvel;

namespace {

const fs::path kSourceDir = MARVEL_SOURCE_DIR;

boards::BoardConfig load(const char* name) {
  auto board = boards::load_board(kSourceDir / "boards" / name);
  INFO((board ? std::string() : board.error().describe()));
  REQUIRE(board.has_value());
  return std::move(*board);
}

}  // namespace

TEST_CASE("V4L2 settings come from the board's camera and rig", "[devices]") {
  SECTION("hil-bench-can: vivid by bus_info, 1280x720 YUYV, the thesis 2x2 averaging") {
    const boards::BoardConfig board = load("hil-bench-can");
    const auto config =
        firmware::v4l2_config(board, std::get<boards::V4l2Camera>(board.devices.camera));
    REQUIRE(config.has_value());
    CHECK(config->left.driver == "vivid");
    CHECK(config->left.bus_info == "platform:vivid-000");
    CHECK(config->right.bus_info == "platform:vivid-001");
    CHECK(config->pixel_format == drivers::v4l2::PixelFormat::yuyv);
    CHECK(config->capture == core::ImageSize{1280, 720});
    CHECK(config->processing == core::ImageSize{288, 227});
    CHECK(config->averaging == 2);
    CHECK(config->frame_period_ns == 33'333'000);
    CHECK(config->stall_timeout_ns == 2'000'000'000);
    CHECK(config->buffer_count == 4);
    CHECK(config->input == -1);
  }
  SECTION("without capture keys the request is the averaged region") {
    boards::BoardConfig board = load("gpio-robot");
    auto& camera = std::get<boards::V4l2Camera>(board.devices.camera);
    camera.capture_width_px.reset();
    camera.capture_height_px.reset();
    camera.frame_period_s.reset();
    const auto config = firmware::v4l2_config(board, camera);
    REQUIRE(config.has_value());
    CHECK(config->capture == core::ImageSize{576, 454});
    CHECK(config->frame_period_ns == drivers::v4l2::V4l2CameraConfig{}.frame_period_ns);
  }
  SECTION("a selector the board file could not have held is named by its key") {
    boards::BoardConfig board = load("gpio-robot");
    auto& camera = std::get<boards::V4l2Camera>(board.devices.camera);
    camera.right = "video1";
    const auto config = firmware::v4l2_config(board, camera);
    REQUIRE_FALSE(config.has_value());
    CHECK(config.error().key == "devices.camera.right");
    CHECK(config.error().code == hal::Error::invalid_argument);
  }
}

TEST_CASE("open_devices reports the first device that fails, by board key", "[devices]") {
  SECTION("no video nodes: the left camera") {
    const auto devices = firmware::open_devices(load("hil-bench-gpio"));
    REQUIRE_FALSE(devices.has_value());
    const firmware::DeviceError& error = devices.error();
    CHECK(error.key == "devices.camera.left");
    CHECK(error.code == hal::Error::device_not_found);
    CHECK(error.describe().starts_with("devices.camera.left: device_not_found: left camera: "));
    CHECK(error.message.find("bus_info=platform:vivid-000") != std::string::npos);
  }
  SECTION("a replay board without its recorded sequence") {
    boards::BoardConfig board = load("host-sim");
    board.devices.sequence->directory = kSourceDir / "no-such-sequence";
    const auto devices = firmware::open_devices(board);
    REQUIRE_FALSE(devices.has_value());
    CHECK(devices.error().key == "devices.sequence.directory");
    CHECK(devices.error().code == hal::Error::not_found);
  }
}

TEST_CASE("open_console opens the board's console link, or names why not", "[devices]") {
  boards::BoardConfig board = load("host-sim");
  firmware::DeviceSet devices;
  sim::SimClock clock{1};
  SECTION("a CAN console on a loopback bus: an ISO-TP link, sharing the set's router") {
    board.buses.push_back({"bench", boards::LoopbackBusConfig{}});
    board.devices.console = boards::CanConsole{"bench", "loopback", 0x7E8, 0x7E0};
    auto link = firmware::open_console(board, devices, clock);
    INFO((link ? std::string() : link.error().describe()));
    REQUIRE(link.has_value());
    REQUIRE(*link != nullptr);
    // Nothing on the bus yet: reading takes nothing, flushing has nothing to wait for.
    std::array<std::byte, 8> buf{};
    CHECK((*link)->read(buf).value() == 0);
    CHECK((*link)->flush(0).value());
  }
  SECTION("a CAN console naming a bus the board does not have") {
    board.devices.console = boards::CanConsole{"nowhere", "", 0x7E8, 0x7E0};
    auto link = firmware::open_console(board, devices, clock);
    REQUIRE_FALSE(link.has_value());
    CHECK(link.error().key == "buses.nowhere");
  }
  SECTION("a serial console whose tty does not exist") {
    board.devices.console = boards::SerialConsole{"/dev/marvel-no-such-tty", 115200};
    auto link = firmware::open_console(board, devices, clock);
    REQUIRE_FALSE(link.has_value());
    CHECK(link.error().key == "devices.console");
    CHECK(link.error().code == hal::Error::device_not_found);
    CHECK(link.error().describe().find("/dev/marvel-no-such-tty") != std::string::npos);
  }
}

namespace {

/// host-sim with replayed cameras (an 18-view synthetic recording written under `dir`), an
/// odrive-spin drive base and its ODrive odometry on a loopback bus "bench": the factory's
/// odrive-spin branch without a V4L2 camera on this machine.
boards::BoardConfig spin_board(const fs::path& dir) {
  (void)test::write_synthetic(
      test::make_synthetic({.views = 18, .step_deg = 20.0, .width = 288, .height = 227}),
      dir / "sequence");
  boards::BoardConfig board = load("host-sim");
  board.devices.sequence = boards::SequenceConfig{dir / "sequence"};
  board.buses.push_back({"bench", boards::LoopbackBusConfig{}});
  boards::OdriveCanOdometry odometry;
  odometry.bus = "bench";
  odometry.can_interface = "loopback";
  odometry.left_node_id = 0;
  odometry.right_node_id = 1;
  odometry.wheel_radius_m = 0.0825;
  odometry.wheel_base_m = 0.42;
  board.devices.odometry = odometry;
  boards::OdriveSpinTurntable spin;
  spin.bus = "bench";
  spin.can_interface = "loopback";
  board.devices.turntable = spin;
  return board;
}

}  // namespace

TEST_CASE("open_devices opens an odrive-spin drive base on the odometry's bus", "[devices]") {
  // The factory's odrive-spin branch opens after the odometry and shares its router.
  test::TempDir tmp("marvel-devices-spin");
  boards::BoardConfig board = spin_board(tmp.path());
  boards::OdriveSpinTurntable spin = std::get<boards::OdriveSpinTurntable>(board.devices.turntable);
  board.devices.turntable = spin;
  SECTION("the turntable is the drive base, described in its place") {
    auto set = firmware::open_devices(board);
    INFO((set ? std::string() : set.error().describe()));
    REQUIRE(set.has_value());
    const auto& lines = (*set)->descriptions();
    const auto at = [&](std::string_view prefix) {
      return std::find_if(lines.begin(), lines.end(),
                          [&](const std::string& l) { return l.starts_with(prefix); }) -
             lines.begin();
    };
    const auto turntable = at("turntable: odrive-spin drive base, nodes ");
    const auto odometry_line = at("odometry: odrive-can nodes 0/1 on bus bench");
    INFO(lines.size() << " lines");
    CHECK(turntable < static_cast<std::ptrdiff_t>(lines.size()));
    CHECK(odometry_line == turntable + 1);  // in the usual order, though opened after it
    // Not homed: a move is refused, as every turntable does before home().
    CHECK((*set)->turntable().move_to(20.0).error() == hal::Error::not_ready);
  }
  SECTION("a setting out of the driver's range names its key") {
    spin.tolerance_deg = -1.0;
    board.devices.turntable = spin;
    auto set = firmware::open_devices(board);
    REQUIRE_FALSE(set.has_value());
    INFO(set.error().describe());
    CHECK(set.error().key.starts_with("devices.turntable."));
  }
}

TEST_CASE("open_devices gives the odrive-spin drive base the board's heartbeat watch settings",
          "[devices]") {
  // What the factory built is read back through the driver's config().
  test::TempDir tmp("marvel-devices-spin-watch");
  boards::BoardConfig board = spin_board(tmp.path());
  boards::OdriveSpinTurntable spin = std::get<boards::OdriveSpinTurntable>(board.devices.turntable);
  const auto built_config = [&]() -> drivers::can::OdriveSpinTurntableConfig {
    board.devices.turntable = spin;
    auto set = firmware::open_devices(board);
    INFO((set ? std::string() : set.error().describe()));
    REQUIRE(set.has_value());
    const auto* drive_base =
        dynamic_cast<const drivers::can::OdriveSpinTurntable*>(&(*set)->turntable());
    REQUIRE(drive_base != nullptr);
    return drive_base->config();
  };
  SECTION("both set: the driver gets the board's values") {
    spin.heartbeat_timeout_s = 2.0;
    spin.closed_loop_grace_s = 1.5;
    const auto config = built_config();
    CHECK(config.heartbeat_timeout_s == 2.0);
    CHECK(config.closed_loop_grace_s == 1.5);
  }
  SECTION("0 turns the silence check off and is passed on as 0") {
    spin.heartbeat_timeout_s = 0.0;
    spin.closed_loop_grace_s = 0.0;
    const auto config = built_config();
    CHECK(config.heartbeat_timeout_s == 0.0);
    CHECK(config.closed_loop_grace_s == 0.0);
  }
  SECTION("absent: the driver's defaults, 0.5 s each") {
    const auto config = built_config();
    CHECK(config.heartbeat_timeout_s == 0.5);
    CHECK(config.closed_loop_grace_s == 0.5);
  }
  SECTION("the shipped can-robot-turning board's values reach the driver") {
    const boards::BoardConfig turning = load("can-robot-turning");
    const auto& shipped = std::get<boards::OdriveSpinTurntable>(turning.devices.turntable);
    REQUIRE(shipped.heartbeat_timeout_s.has_value());
    REQUIRE(shipped.closed_loop_grace_s.has_value());
    spin.heartbeat_timeout_s = shipped.heartbeat_timeout_s;
    spin.closed_loop_grace_s = shipped.closed_loop_grace_s;
    const auto config = built_config();
    CHECK(config.heartbeat_timeout_s == *shipped.heartbeat_timeout_s);
    CHECK(config.closed_loop_grace_s == *shipped.closed_loop_grace_s);
  }
  SECTION("a value the loader did not check is refused by the driver's range, by key") {
    // A BoardConfig built in code skips the loader's ranges; the factory's invalid_field()
    // check still names the board key.
    const auto refused = [&](const char* key) {
      board.devices.turntable = spin;
      auto set = firmware::open_devices(board);
      REQUIRE_FALSE(set.has_value());
      INFO(set.error().describe());
      CHECK(set.error().key == key);
    };
    SECTION("heartbeat_timeout_s 61") {
      spin.heartbeat_timeout_s = 61.0;
      refused("devices.turntable.heartbeat_timeout_s");
    }
    SECTION("closed_loop_grace_s -1") {
      spin.closed_loop_grace_s = -1.0;
      refused("devices.turntable.closed_loop_grace_s");
    }
  }
}
