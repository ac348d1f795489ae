// The typed, validated settings of one board: rig, acquisition, grid, capacity, budgets, devices.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <variant>
#include <vector>

#include "marvel/core/capacity.hpp"
#include "marvel/core/image.hpp"
#include "marvel/core/perf.hpp"
#include "marvel/core/rig.hpp"

namespace marvel::boards {

inline constexpr double kMmPerInch = 25.4;
inline constexpr double kMmPerFoot = 304.8;

/// [board]: what the board is.
struct BoardInfo {
  std::string name;         ///< Short identifier, e.g. "host-sim".
  std::string description;  ///< One line for humans.
};

/// [rig.capture]: the sensor image before averaging (thesis 2.3.2: 576x454 averaged 2x2).
/// The processing image (StereoRig::image) is exactly sensor / averaging in each dimension.
struct CaptureConfig {
  core::ImageSize sensor;  ///< Pixels delivered by the camera.
  int averaging = 1;       ///< Side of the square block averaged into one processing pixel.
};

/// How the 360-degree views are taken (thesis 2.3.5).
enum class AcquisitionMode : std::uint8_t {
  turntable,      ///< Cameras on a motor-driven turntable ("turntable").
  robot_turning,  ///< The robot turns in place ("robot-turning").
};

/// Stable name as written in board files: "turntable" or "robot-turning".
[[nodiscard]] std::string_view to_string(AcquisitionMode mode) noexcept;

/// [acquisition]. Invariant: views * step_angle_deg == 360 (full coverage, thesis 2.3.5).
struct AcquisitionConfig {
  AcquisitionMode mode = AcquisitionMode::turntable;
  int views = 0;                 ///< Stereo pairs per 360-degree data set (8 or 18 in the thesis).
  double step_angle_deg = 0.0;   ///< Rotation between consecutive views.
  double speed_deg_per_s = 0.0;  ///< Rotation speed of the turntable or the turning robot.
  double angle_accuracy_deg = 0.0;  ///< Positioning accuracy of one step (thesis: < 2 deg stepper).
};

/// [grid]: the floor occupancy grid (thesis 4.3, 8.5).
struct GridConfig {
  double size_ft = 0.0;  ///< Side of one grid square, feet (thesis default 1; tested 0.5-3).
  [[nodiscard]] constexpr double size_mm() const noexcept { return size_ft * kMmPerFoot; }
};

/// [budgets_ms]: time budgets of the pipeline stages, converted to nanoseconds.
struct StageBudgets {
  std::array<std::uint64_t, core::kStageCount> budget_ns{};  ///< Per core::Stage; 0 = no budget.

  [[nodiscard]] constexpr std::uint64_t of(core::Stage stage) const noexcept {
    return budget_ns[static_cast<std::size_t>(stage)];
  }
  /// Sets every stage's budget in `counters` (0 disables overrun counting for a stage).
  constexpr void apply_to(core::PerfCounters& counters) const noexcept {
    for (std::size_t i = 0; i < core::kStageCount; ++i) {
      counters.set_budget(static_cast<core::Stage>(i), budget_ns[i]);
    }
  }
};

// ---- [buses.<name>]: named CAN buses the devices refer to by `bus = "<name>"`. ----

struct SocketCanBusConfig {
  static constexpr std::string_view kKind = "socketcan";  ///< Linux SocketCAN (can0, vcan0).
  std::string can_interface;   ///< Network interface, key `interface`, at most 15 characters.
  std::optional<int> bitrate;  ///< Expected bit/s (set outside with `ip link`; documentation).
};
struct SlcanBusConfig {
  static constexpr std::string_view kKind = "slcan";  ///< LAWICEL serial adapter, userspace.
  std::string tty;                                    ///< Serial device, absolute path.
  std::optional<int> bitrate;      ///< CAN bit/s, a LAWICEL rate (10k-1M); absent: 500k.
  std::optional<int> serial_baud;  ///< Serial line rate; absent: 115200.
};
struct LoopbackBusConfig {
  static constexpr std::string_view kKind = "loopback";  ///< In-process bus (tests, simulation).
};
using BusConfig = std::variant<SocketCanBusConfig, SlcanBusConfig, LoopbackBusConfig>;

/// One [buses.<name>] table.
struct NamedBus {
  std::string name;  ///< The table name, e.g. "can0"; letters, digits, '_' and '-'.
  BusConfig bus;
};

/// What a bus is for people: the interface, the tty, or "loopback".
[[nodiscard]] std::string bus_endpoint(const BusConfig& bus);

// ---- [devices]: one table per device; `kind` picks the alternative, each with its own keys. ----
// Every alternative has kKind, the `kind` string that selects it. Optional keys left out take
// the driver's default (drivers/include/marvel/drivers/...: V4l2CameraConfig,
// MksTurntableConfig, StepDirTurntableConfig, OdriveSpinTurntableConfig, OdriveOdometryConfig).

struct ReplayCamera {
  static constexpr std::string_view kKind = "replay";  ///< Images from [devices.sequence].
};
struct V4l2Camera {
  static constexpr std::string_view kKind = "v4l2";
  /// Node selectors: an absolute node path ("/dev/video0") or driver=, card=, bus_info= terms
  /// matched against VIDIOC_QUERYCAP ("driver=vivid,bus_info=platform:vivid-000").
  std::string left;
  std::string right;
  std::string pixel_format;  ///< V4L2 FourCC to request first: "GREY" or "YUYV".
  /// Size requested from the device; absent: [rig.capture] (or the rig image). A larger
  /// capture is cropped about its centre to the averaged region.
  std::optional<int> capture_width_px;
  std::optional<int> capture_height_px;
  std::optional<double> frame_period_s;   ///< Nominal frame period; pairs match within half.
  std::optional<double> stall_timeout_s;  ///< A camera silent this long has stalled.
  std::optional<int> buffers;             ///< mmap buffers per camera.
  std::optional<int> input;               ///< VIDIOC_S_INPUT index; absent: keep the current.
};
using CameraConfig = std::variant<ReplayCamera, V4l2Camera>;

struct ReplayTurntable {
  static constexpr std::string_view kKind = "replay";  ///< Angles from [devices.sequence].
};
struct MksCanTurntable {
  static constexpr std::string_view kKind = "mks-can";  ///< MKS SERVO closed-loop stepper on CAN.
  std::string bus;                                      ///< Name of a [buses.<name>] table.
  std::string can_interface;                 ///< Filled by the loader: bus_endpoint() of that bus.
  int node_id = 0;                           ///< CAN id of the drive, 1-2047.
  std::optional<int> pulses_per_rev;         ///< Microstep pulses per motor revolution.
  std::optional<double> gear_ratio;          ///< Motor revolutions per table revolution.
  std::optional<int> speed;                  ///< Motor speed of moves, rpm.
  std::optional<int> acceleration;           ///< MKS acceleration code.
  std::optional<double> home_timeout_s;      ///< Homing must complete within this.
  std::optional<double> move_timeout_s;      ///< A move must complete within this.
  std::optional<double> reply_timeout_s;     ///< A command must be acknowledged within this.
  std::optional<std::string> position_mode;  ///< "pulses" (0xFE) or "axis" (0xF5).
};
struct GpioStepDirTurntable {
  static constexpr std::string_view kKind = "gpio-stepdir";  ///< Step/dir driver on GPIO lines.
  std::string chip;       ///< GPIO chip name, path or label, e.g. "gpiochip0", "gpio-sim.0".
  std::string step_line;  ///< Line names (libgpiod names, as `gpioinfo` shows).
  std::string dir_line;
  std::optional<std::string> enable_line;     ///< Absent: the driver is always enabled.
  std::string home_line;                      ///< Home switch input.
  int steps_per_rev = 0;                      ///< Step pulses per motor revolution (microsteps in).
  std::optional<double> gear_ratio;           ///< Motor revolutions per table revolution.
  std::optional<bool> home_active_low;        ///< The switch pulls the line low when pressed.
  std::optional<bool> enable_active_low;      ///< The enable input is active low.
  std::optional<bool> dir_high_is_ccw;        ///< DIR high turns counter-clockwise.
  std::optional<double> max_step_rate_hz;     ///< Cruise step rate.
  std::optional<double> ramp;                 ///< Acceleration, steps/s^2.
  std::optional<double> start_step_rate_hz;   ///< First and last step rate of a ramp.
  std::optional<double> homing_step_rate_hz;  ///< Rate while seeking the switch.
  std::optional<bool> home_ccw;               ///< Seek home counter-clockwise.
  std::optional<double> home_angle_deg;       ///< Table angle where the switch activates.
  std::optional<double> max_home_travel_deg;  ///< Missed home after this much travel.
  std::optional<double> home_timeout_s;
  std::optional<double> move_timeout_s;
};
/// The robot's drive base as the turntable (robot-turning mode): the two ODrive wheel axes of
/// [devices.odometry] (kind "odrive-can", same bus) spun in opposite directions, the heading
/// from that odometry. Wheel geometry and signs come from [devices.odometry], not repeated here.
struct OdriveSpinTurntable {
  static constexpr std::string_view kKind = "odrive-spin";
  std::string bus;                       ///< Name of a [buses.<name>] table: devices.odometry.bus.
  std::string can_interface;             ///< Filled by the loader: bus_endpoint() of that bus.
  std::optional<std::string> direction;  ///< "ccw" (default) or "cw": how moves turn.
  std::optional<double> spin_rate_deg_per_s;  ///< Absent: [acquisition] speed_deg_per_s.
  std::optional<double> tolerance_deg;        ///< A move ends within this of its target.
  std::optional<double> slowdown_band_deg;    ///< Proportional slow-down before the target.
  std::optional<double> min_rate_deg_per_s;   ///< Lowest rate of the slow-down.
  std::optional<double> move_timeout_s;       ///< A move must complete within this.
  std::optional<double> home_timeout_s;       ///< The first heading, within this.
  std::optional<double> command_period_s;     ///< Set_Input_Vel period while moving.
  /// Heartbeat watch: a wheel silent this long while homing or moving faults; 0: not checked.
  std::optional<double> heartbeat_timeout_s;
  /// Time the closed-loop request of home() has to take effect before axis_state is checked.
  std::optional<double> closed_loop_grace_s;
};
using TurntableConfig =
    std::variant<ReplayTurntable, MksCanTurntable, GpioStepDirTurntable, OdriveSpinTurntable>;

struct ReplayOdometry {
  static constexpr std::string_view kKind = "replay";  ///< Poses from [devices.sequence].
};
struct OdriveCanOdometry {
  static constexpr std::string_view kKind = "odrive-can";  ///< Two ODrive axes (CANSimple).
  std::string bus;                                         ///< Name of a [buses.<name>] table.
  std::string can_interface;  ///< Filled by the loader: bus_endpoint() of that bus.
  int left_node_id = 0;       ///< CANSimple node ids, 0-63 (keys left_node, right_node).
  int right_node_id = 0;
  double wheel_radius_m = 0.0;   ///< Drive wheel radius.
  double wheel_base_m = 0.0;     ///< Distance between the wheel contact points.
  double wheel_radius_mm = 0.0;  ///< Filled by the loader from wheel_radius_m.
  double track_width_mm = 0.0;   ///< Filled by the loader from wheel_base_m.
  std::optional<int> left_sign;  ///< +1 or -1 (mirrored motors).
  std::optional<int> right_sign;
  std::optional<double> stale_timeout_s;   ///< read() fails when a wheel is older than this.
  std::optional<double> request_period_s;  ///< > 0: RTR requests at this period.
};
struct NoOdometry {
  static constexpr std::string_view kKind = "none";  ///< No odometry (turntable rigs).
};
using OdometryConfig = std::variant<ReplayOdometry, OdriveCanOdometry, NoOdometry>;

struct FileStorageConfig {
  static constexpr std::string_view kKind = "file";  ///< drivers::FileStorage.
  std::filesystem::path directory;  ///< Resolved against the board directory (see BoardConfig).
};
using StorageConfig = std::variant<FileStorageConfig>;

struct StdioConsole {
  static constexpr std::string_view kKind = "stdio";  ///< The process's stdin/stdout.
};
struct SerialConsole {
  static constexpr std::string_view kKind = "serial";
  std::string device;  ///< Serial tty, e.g. "/dev/ttyS0".
  int baud = 0;        ///< Line rate, bits per second.
};
struct CanConsole {
  static constexpr std::string_view kKind = "can";  ///< ISO 15765-2 (ISO-TP) on a named bus.
  std::string bus;            ///< Name of a [buses.<name>] table (may be the drives' bus).
  std::string can_interface;  ///< Filled by the loader: bus_endpoint() of that bus.
  int tx_id = 0;              ///< 11-bit CAN id the robot sends on, 0-2047.
  int rx_id = 0;              ///< 11-bit CAN id the robot listens on, 0-2047.
};
using ConsoleConfig = std::variant<StdioConsole, SerialConsole, CanConsole>;

/// [devices.sequence]: a recorded image/pose sequence for the replay devices.
struct SequenceConfig {
  std::filesystem::path directory;  ///< Resolved against the board directory; need not exist yet.
};

struct DevicesConfig {
  CameraConfig camera;
  TurntableConfig turntable;
  OdometryConfig odometry;
  StorageConfig storage;
  ConsoleConfig console;
  std::optional<SequenceConfig> sequence;  ///< Present whenever any device is a replay device.
};

/// The `kind` string of the alternative a device variant holds, e.g. "v4l2".
template <class... Kinds>
[[nodiscard]] constexpr std::string_view kind_of(const std::variant<Kinds...>& device) noexcept {
  return std::visit([](const auto& d) { return std::remove_cvref_t<decltype(d)>::kKind; }, device);
}

/// A loaded board. Every field is validated (see board_loader.hpp for the rules); the struct is
/// fixed settings only, no changing state. Paths in the file that are relative are resolved
/// against the board directory, lexically (`directory / value`, normalised), so a relative
/// `directory` gives relative results and nothing is touched on disk.
struct BoardConfig {
  std::filesystem::path directory;  ///< The board directory as the caller named it.
  std::filesystem::path file;       ///< directory / "board.toml".
  BoardInfo board;
  core::StereoRig rig;                   ///< [rig], lengths converted to millimetres.
  std::optional<CaptureConfig> capture;  ///< [rig.capture], when the sensor is averaged.
  AcquisitionConfig acquisition;
  GridConfig grid;
  const core::CapacityProfile* capacity = nullptr;  ///< Never null once loaded; core's table.
  StageBudgets budgets;
  std::vector<NamedBus> buses;  ///< [buses.*], sorted by name.
  DevicesConfig devices;

  /// The bus named `name`; nullptr if the board defines none of that name.
  [[nodiscard]] const NamedBus* find_bus(std::string_view name) const noexcept;
};

}  // namespace marvel::boards
