// Board-file loader: toml++ parsing, the table-driven key schema, and the consistency checks.
#include "marvel/boards/board_loader.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <span>
#include <sstream>
#include <system_error>
#include <tuple>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include <toml++/toml.h>

#include "marvel/boards/schema.hpp"
#include "marvel/drivers/v4l2/v4l2_config.hpp"
#include "marvel/hal/config/toml_values.hpp"

namespace marvel::boards {
namespace {

namespace fs = std::filesystem;

// ================================ The schema ================================
// A section of the file is read into a struct S; each key is one Field<S>: the TOML key, the
// member it lands in, and its rule. The member's type fixes the value type and whether the key
// is required (std::optional members are optional):
//   double -> number (integer or float), int -> integer, std::string -> string,
//   std::filesystem::path -> path (resolved against the board directory).

template <class S>
using Target =
    std::variant<double S::*, std::optional<double> S::*, int S::*, std::optional<int> S::*,
                 std::string S::*, std::optional<std::string> S::*, fs::path S::*, bool S::*,
                 std::optional<bool> S::*>;

/// Checks a string value beyond its length and choices: nullopt if valid, else what is wrong.
using StringCheck = std::optional<std::string> (*)(std::string_view value);

struct Rule {
  Range range{};                                ///< On the value, or on a string's length.
  std::span<const std::string_view> choices{};  ///< Non-empty: the only allowed strings.
  bool absolute_path = false;                   ///< Strings: must start with '/'.
  StringCheck check = nullptr;                  ///< Strings: a further check (invalid_value).
  std::string_view unit{};                      ///< Unit of the value in the file.
  std::string_view doc{};                       ///< Meaning and thesis source.
};

template <class S>
struct Field {
  std::string_view key;
  Target<S> target;
  Rule rule;
};

// value_type() and is_required() follow the alternative order of Target<S>.
template <class S>
constexpr ValueType value_type(const Field<S>& field) noexcept {
  switch (field.target.index()) {
    case 0:
    case 1: return ValueType::number;
    case 2:
    case 3: return ValueType::integer;
    case 4:
    case 5: return ValueType::string;
    case 6: return ValueType::path;
    default: return ValueType::boolean;
  }
}

template <class S>
constexpr bool is_required(const Field<S>& field) noexcept {
  const std::size_t i = field.target.index();
  return i == 0 || i == 2 || i == 4 || i == 6 || i == 7;
}

// String lengths.
constexpr Range kNameLength = closed(1, 64);
constexpr Range kTextLength = closed(1, 200);
constexpr Range kPathLength = closed(1, 4096);
constexpr Range kInterfaceLength = closed(1, 15);  // IFNAMSIZ - 1

// ---- [board] ----
constexpr std::array<Field<BoardInfo>, 2> kBoardFields{{
    {"name", &BoardInfo::name, {.range = kNameLength, .doc = "short board identifier"}},
    {"description", &BoardInfo::description, {.range = kTextLength, .doc = "one line for humans"}},
}};

// ---- [rig] (thesis 2.3.1-2.3.2, 2.4) ----
struct RigFile {
  int image_width_px = 0;
  int image_height_px = 0;
  double pixel_width_mm = 0.0;
  double pixel_height_mm = 0.0;
  double focal_length_mm = 0.0;
  double baseline_in = 0.0;
  double camera_height_in = 0.0;
  double left_centre_x_px = 0.0;
  double left_centre_y_px = 0.0;
  double right_centre_x_px = 0.0;
  double right_centre_y_px = 0.0;
};

constexpr Range kImageSide = closed(1, 8192);
constexpr Range kCentre = closed(0, 8192);

constexpr std::array<Field<RigFile>, 11> kRigFields{{
    {"image_width_px",
     &RigFile::image_width_px,
     {.range = kImageSide, .unit = "px", .doc = "processing image width, after averaging (2.3.2)"}},
    {"image_height_px",
     &RigFile::image_height_px,
     {.range = kImageSide, .unit = "px", .doc = "processing image height, after averaging"}},
    {"pixel_width_mm",
     &RigFile::pixel_width_mm,
     {.range = positive_up_to(1), .unit = "mm", .doc = "w, effective pixel width (Eq. 2.1)"}},
    {"pixel_height_mm",
     &RigFile::pixel_height_mm,
     {.range = positive_up_to(1), .unit = "mm", .doc = "h, effective pixel height (Eq. 2.3)"}},
    {"focal_length_mm",
     &RigFile::focal_length_mm,
     {.range = positive_up_to(100), .unit = "mm", .doc = "f, lens focal length"}},
    {"baseline_in",
     &RigFile::baseline_in,
     {.range = positive_up_to(40), .unit = "in", .doc = "b, optical-axis separation"}},
    {"camera_height_in",
     &RigFile::camera_height_in,
     {.range = positive_up_to(120), .unit = "in", .doc = "h_c, optical axes above the floor"}},
    {"left_centre_x_px",
     &RigFile::left_centre_x_px,
     {.range = kCentre, .unit = "px", .doc = "left image centre x, processing image (2.4)"}},
    {"left_centre_y_px",
     &RigFile::left_centre_y_px,
     {.range = kCentre, .unit = "px", .doc = "left image centre y, processing image"}},
    {"right_centre_x_px",
     &RigFile::right_centre_x_px,
     {.range = kCentre, .unit = "px", .doc = "right image centre x, processing image"}},
    {"right_centre_y_px",
     &RigFile::right_centre_y_px,
     {.range = kCentre, .unit = "px", .doc = "right image centre y, processing image"}},
}};

// ---- [rig.capture] ----
struct CaptureFile {
  int width_px = 0;
  int height_px = 0;
  int averaging = 0;
};

constexpr std::array<Field<CaptureFile>, 3> kCaptureFields{{
    {"width_px",
     &CaptureFile::width_px,
     {.range = closed(1, 16384), .unit = "px", .doc = "sensor image width before averaging"}},
    {"height_px",
     &CaptureFile::height_px,
     {.range = closed(1, 16384), .unit = "px", .doc = "sensor image height before averaging"}},
    {"averaging",
     &CaptureFile::averaging,
     {.range = closed(1, 8), .doc = "side of the square pixel block averaged into one"}},
}};

// ---- [acquisition] (thesis 2.3.5) ----
struct AcquisitionFile {
  std::string mode;
  int views = 0;
  double step_angle_deg = 0.0;
  double speed_deg_per_s = 0.0;
  double angle_accuracy_deg = 0.0;
};

constexpr std::array<std::string_view, 2> kModeNames{"turntable", "robot-turning"};

constexpr std::array<Field<AcquisitionFile>, 5> kAcquisitionFields{{
    {"mode",
     &AcquisitionFile::mode,
     {.range = kNameLength, .choices = kModeNames, .doc = "how the views are taken"}},
    {"views",
     &AcquisitionFile::views,
     {.range = closed(1, 360), .doc = "stereo pairs per 360-degree data set"}},
    {"step_angle_deg",
     &AcquisitionFile::step_angle_deg,
     {.range = positive_up_to(360), .unit = "deg", .doc = "rotation between views"}},
    {"speed_deg_per_s",
     &AcquisitionFile::speed_deg_per_s,
     {.range = positive_up_to(360), .unit = "deg/s", .doc = "rotation speed"}},
    {"angle_accuracy_deg",
     &AcquisitionFile::angle_accuracy_deg,
     {.range = positive_up_to(10), .unit = "deg", .doc = "positioning accuracy of one step"}},
}};

// ---- [grid] (thesis 4.3, 8.5) ----
constexpr std::array<Field<GridConfig>, 1> kGridFields{{
    {"size_ft",
     &GridConfig::size_ft,
     {.range = closed(0.25, 4),
      .unit = "ft",
      .doc = "grid square side; thesis 1 ft, tested 0.5/1/2/3 ft"}},
}};

// ---- [capacity] ----
struct CapacityFile {
  std::string profile;
};

constexpr auto kProfileNames = [] {
  std::array<std::string_view, core::kCapacityProfiles.size()> names{};
  for (std::size_t i = 0; i < names.size(); ++i) names[i] = core::kCapacityProfiles[i]->name;
  return names;
}();

constexpr std::array<Field<CapacityFile>, 1> kCapacityFields{{
    {"profile",
     &CapacityFile::profile,
     {.range = kNameLength,
      .choices = kProfileNames,
      .doc = "compiled capacity profile (core/capacity.hpp)"}},
}};

// ---- [budgets_ms]: one optional key per core::Stage, in core::kStageNames order ----
struct BudgetsFile {
  std::optional<double> acquire;
  std::optional<double> edges;
  std::optional<double> matching;
  std::optional<double> vertical_edges;
  std::optional<double> view_assembly;
  std::optional<double> floor_grid;
  std::optional<double> recognition;
  std::optional<double> model_update;
  std::optional<double> persistence;
};

constexpr Rule kBudgetRule{.range = positive_up_to(600'000), .unit = "ms", .doc = "stage budget"};

constexpr std::array<Field<BudgetsFile>, core::kStageCount> kBudgetFields{{
    {"acquire", &BudgetsFile::acquire, kBudgetRule},
    {"edges", &BudgetsFile::edges, kBudgetRule},
    {"matching", &BudgetsFile::matching, kBudgetRule},
    {"vertical_edges", &BudgetsFile::vertical_edges, kBudgetRule},
    {"view_assembly", &BudgetsFile::view_assembly, kBudgetRule},
    {"floor_grid", &BudgetsFile::floor_grid, kBudgetRule},
    {"recognition", &BudgetsFile::recognition, kBudgetRule},
    {"model_update", &BudgetsFile::model_update, kBudgetRule},
    {"persistence", &BudgetsFile::persistence, kBudgetRule},
}};

constexpr bool budget_keys_match_stages() {
  for (std::size_t i = 0; i < core::kStageCount; ++i) {
    if (kBudgetFields[i].key != core::kStageNames[i]) return false;
  }
  return true;
}
static_assert(budget_keys_match_stages(), "[budgets_ms] keys must be core::kStageNames, in order");

// ---- [devices.*]: the keys of each kind (besides `kind`) ----
constexpr std::array<std::string_view, 2> kPixelFormats{"GREY", "YUYV"};

std::optional<std::string> check_selector(std::string_view value) {
  auto parsed = drivers::v4l2::parse_selector(value);
  if (parsed) return std::nullopt;
  return std::move(parsed.error());
}

std::optional<std::string> check_bus_name(std::string_view value) {
  for (const char c : value) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-';
    if (!ok) return std::string("bus names use letters, digits, '_' and '-'");
  }
  return std::nullopt;
}

constexpr Range kTimeout = positive_up_to(3600);
constexpr Rule kBusRule{.range = closed(1, 32), .check = check_bus_name, .doc = "a [buses.<name>]"};

constexpr std::array<Field<V4l2Camera>, 9> kV4l2Fields{{
    {"left",
     &V4l2Camera::left,
     {.range = kPathLength,
      .check = check_selector,
      .doc = "left camera: node path, or driver=/card=/bus_info= terms"}},
    {"right",
     &V4l2Camera::right,
     {.range = kPathLength,
      .check = check_selector,
      .doc = "right camera: node path, or driver=/card=/bus_info= terms"}},
    {"pixel_format",
     &V4l2Camera::pixel_format,
     {.range = kNameLength, .choices = kPixelFormats, .doc = "V4L2 FourCC to request first"}},
    {"capture_width_px",
     &V4l2Camera::capture_width_px,
     {.range = closed(1, 16384),
      .unit = "px",
      .doc = "capture width requested; cropped about the centre"}},
    {"capture_height_px",
     &V4l2Camera::capture_height_px,
     {.range = closed(1, 16384), .unit = "px", .doc = "capture height requested"}},
    {"frame_period_s",
     &V4l2Camera::frame_period_s,
     {.range = positive_up_to(10), .unit = "s", .doc = "frame period; pairs match within half"}},
    {"stall_timeout_s",
     &V4l2Camera::stall_timeout_s,
     {.range = kTimeout, .unit = "s", .doc = "a camera silent this long has stalled"}},
    {"buffers", &V4l2Camera::buffers, {.range = closed(2, 32), .doc = "mmap buffers per camera"}},
    {"input", &V4l2Camera::input, {.range = closed(0, 255), .doc = "VIDIOC_S_INPUT index"}},
}};

constexpr std::array<std::string_view, 2> kMksPositionModes{"pulses", "axis"};

constexpr std::array<Field<MksCanTurntable>, 10> kMksCanFields{{
    {"bus", &MksCanTurntable::bus, kBusRule},
    {"node_id", &MksCanTurntable::node_id, {.range = closed(1, 2047), .doc = "drive CAN id"}},
    {"pulses_per_rev",
     &MksCanTurntable::pulses_per_rev,
     {.range = closed(1, 1'000'000), .doc = "microstep pulses per motor revolution"}},
    {"gear_ratio",
     &MksCanTurntable::gear_ratio,
     {.range = positive_up_to(1000), .doc = "motor revolutions per table revolution"}},
    {"speed",
     &MksCanTurntable::speed,
     {.range = closed(1, 3000), .unit = "rpm", .doc = "motor speed of moves"}},
    {"acceleration",
     &MksCanTurntable::acceleration,
     {.range = closed(0, 255), .doc = "MKS acceleration code"}},
    {"home_timeout_s",
     &MksCanTurntable::home_timeout_s,
     {.range = kTimeout, .unit = "s", .doc = "homing must complete within this"}},
    {"move_timeout_s",
     &MksCanTurntable::move_timeout_s,
     {.range = kTimeout, .unit = "s", .doc = "a move must complete within this"}},
    {"reply_timeout_s",
     &MksCanTurntable::reply_timeout_s,
     {.range = positive_up_to(10), .unit = "s", .doc = "a command must be acknowledged within"}},
    {"position_mode",
     &MksCanTurntable::position_mode,
     {.range = kNameLength, .choices = kMksPositionModes, .doc = "absolute-move command"}},
}};

constexpr Rule kLineRule{.range = kNameLength, .doc = "GPIO line name"};
constexpr Rule kRateRule{.range = positive_up_to(1'000'000), .unit = "Hz"};

constexpr std::array<Field<GpioStepDirTurntable>, 19> kGpioStepDirFields{{
    {"chip",
     &GpioStepDirTurntable::chip,
     {.range = kNameLength, .doc = "GPIO chip name, path or label"}},
    {"step_line", &GpioStepDirTurntable::step_line, kLineRule},
    {"dir_line", &GpioStepDirTurntable::dir_line, kLineRule},
    {"enable_line", &GpioStepDirTurntable::enable_line, kLineRule},
    {"home_line", &GpioStepDirTurntable::home_line, kLineRule},
    {"steps_per_rev",
     &GpioStepDirTurntable::steps_per_rev,
     {.range = closed(1, 10'000'000), .doc = "step pulses per motor revolution"}},
    {"gear_ratio",
     &GpioStepDirTurntable::gear_ratio,
     {.range = positive_up_to(1000), .doc = "motor revolutions per table revolution"}},
    {"home_active_low",
     &GpioStepDirTurntable::home_active_low,
     {.doc = "the home switch pulls its line low"}},
    {"enable_active_low",
     &GpioStepDirTurntable::enable_active_low,
     {.doc = "the enable input is active low"}},
    {"dir_high_is_ccw",
     &GpioStepDirTurntable::dir_high_is_ccw,
     {.doc = "DIR high turns counter-clockwise"}},
    {"max_step_rate_hz", &GpioStepDirTurntable::max_step_rate_hz, kRateRule},
    {"ramp",
     &GpioStepDirTurntable::ramp,
     {.range = positive_up_to(1e7), .unit = "steps/s^2", .doc = "trapezoid acceleration"}},
    {"start_step_rate_hz", &GpioStepDirTurntable::start_step_rate_hz, kRateRule},
    {"homing_step_rate_hz", &GpioStepDirTurntable::homing_step_rate_hz, kRateRule},
    {"home_ccw", &GpioStepDirTurntable::home_ccw, {.doc = "seek home counter-clockwise"}},
    {"home_angle_deg",
     &GpioStepDirTurntable::home_angle_deg,
     {.range = {Bound::inclusive, 0, Bound::exclusive, 360}, .unit = "deg"}},
    {"max_home_travel_deg",
     &GpioStepDirTurntable::max_home_travel_deg,
     {.range = positive_up_to(3600), .unit = "deg", .doc = "missed home after this travel"}},
    {"home_timeout_s",
     &GpioStepDirTurntable::home_timeout_s,
     {.range = kTimeout, .unit = "s", .doc = "homing must complete within this"}},
    {"move_timeout_s",
     &GpioStepDirTurntable::move_timeout_s,
     {.range = kTimeout, .unit = "s", .doc = "a move must complete within this"}},
}};

constexpr std::array<std::string_view, 2> kSpinDirections{"ccw", "cw"};

constexpr std::array<Field<OdriveSpinTurntable>, 11> kOdriveSpinFields{{
    {"bus", &OdriveSpinTurntable::bus, kBusRule},
    {"direction",
     &OdriveSpinTurntable::direction,
     {.range = kNameLength,
      .choices = kSpinDirections,
      .doc = "turning direction of moves, seen from above (default ccw)"}},
    {"spin_rate_deg_per_s",
     &OdriveSpinTurntable::spin_rate_deg_per_s,
     {.range = positive_up_to(360),
      .unit = "deg/s",
      .doc = "turning rate; absent: acquisition.speed_deg_per_s"}},
    {"tolerance_deg",
     &OdriveSpinTurntable::tolerance_deg,
     {.range = positive_up_to(10), .unit = "deg", .doc = "a move ends within this of its target"}},
    {"slowdown_band_deg",
     &OdriveSpinTurntable::slowdown_band_deg,
     {.range = positive_up_to(180),
      .unit = "deg",
      .doc = "proportional slow-down before a target"}},
    {"min_rate_deg_per_s",
     &OdriveSpinTurntable::min_rate_deg_per_s,
     {.range = positive_up_to(360), .unit = "deg/s", .doc = "lowest rate of the slow-down"}},
    {"move_timeout_s",
     &OdriveSpinTurntable::move_timeout_s,
     {.range = kTimeout, .unit = "s", .doc = "a move must complete within this"}},
    {"home_timeout_s",
     &OdriveSpinTurntable::home_timeout_s,
     {.range = kTimeout, .unit = "s", .doc = "the first odometry heading, within this"}},
    {"command_period_s",
     &OdriveSpinTurntable::command_period_s,
     {.range = positive_up_to(1), .unit = "s", .doc = "Set_Input_Vel period while moving"}},
    {"heartbeat_timeout_s",
     &OdriveSpinTurntable::heartbeat_timeout_s,
     {.range = closed(0, 60),
      .unit = "s",
      .doc = "a wheel without a heartbeat this long while homing or moving faults; 0: off"}},
    {"closed_loop_grace_s",
     &OdriveSpinTurntable::closed_loop_grace_s,
     {.range = closed(0, 60),
      .unit = "s",
      .doc = "time for home()'s closed-loop request before axis_state is checked"}},
}};

constexpr Rule kSignRule{.range = closed(-1, 1), .doc = "+1 or -1"};

constexpr std::array<Field<OdriveCanOdometry>, 9> kOdriveCanFields{{
    {"bus", &OdriveCanOdometry::bus, kBusRule},
    {"left_node",
     &OdriveCanOdometry::left_node_id,
     {.range = closed(0, 63), .doc = "CANSimple node id, left wheel"}},
    {"right_node",
     &OdriveCanOdometry::right_node_id,
     {.range = closed(0, 63), .doc = "CANSimple node id, right wheel"}},
    {"wheel_radius_m",
     &OdriveCanOdometry::wheel_radius_m,
     {.range = positive_up_to(2), .unit = "m", .doc = "drive wheel radius"}},
    {"wheel_base_m",
     &OdriveCanOdometry::wheel_base_m,
     {.range = positive_up_to(5), .unit = "m", .doc = "distance between the wheel contacts"}},
    {"left_sign", &OdriveCanOdometry::left_sign, kSignRule},
    {"right_sign", &OdriveCanOdometry::right_sign, kSignRule},
    {"stale_timeout_s",
     &OdriveCanOdometry::stale_timeout_s,
     {.range = positive_up_to(60), .unit = "s", .doc = "a wheel older than this is stale"}},
    {"request_period_s",
     &OdriveCanOdometry::request_period_s,
     {.range = closed(0, 10), .unit = "s", .doc = "> 0: RTR requests at this period"}},
}};

constexpr std::array<Field<SocketCanBusConfig>, 2> kSocketCanFields{{
    {"interface",
     &SocketCanBusConfig::can_interface,
     {.range = kInterfaceLength, .doc = "network interface, e.g. can0, vcan0"}},
    {"bitrate",
     &SocketCanBusConfig::bitrate,
     {.range = closed(10'000, 1'000'000), .unit = "bit/s", .doc = "expected bit rate"}},
}};

constexpr std::array<Field<SlcanBusConfig>, 3> kSlcanFields{{
    {"tty",
     &SlcanBusConfig::tty,
     {.range = kPathLength, .absolute_path = true, .doc = "serial device of the adapter"}},
    {"bitrate",
     &SlcanBusConfig::bitrate,
     {.range = closed(10'000, 1'000'000), .unit = "bit/s", .doc = "CAN bit rate (LAWICEL)"}},
    {"serial_baud",
     &SlcanBusConfig::serial_baud,
     {.range = closed(1200, 4'000'000), .unit = "bit/s", .doc = "serial line rate"}},
}};

constexpr std::array<Field<FileStorageConfig>, 1> kFileStorageFields{{
    {"directory",
     &FileStorageConfig::directory,
     {.range = kPathLength, .doc = "blob directory, relative to the board directory"}},
}};

constexpr std::array<Field<SerialConsole>, 2> kSerialFields{{
    {"device",
     &SerialConsole::device,
     {.range = kPathLength, .absolute_path = true, .doc = "serial tty"}},
    {"baud", &SerialConsole::baud, {.range = closed(50, 4'000'000), .unit = "bit/s"}},
}};

constexpr std::array<Field<CanConsole>, 3> kCanConsoleFields{{
    {"bus", &CanConsole::bus, kBusRule},
    {"tx_id", &CanConsole::tx_id, {.range = closed(0, 2047), .doc = "CAN id sent on"}},
    {"rx_id", &CanConsole::rx_id, {.range = closed(0, 2047), .doc = "CAN id listened on"}},
}};

constexpr std::array<Field<SequenceConfig>, 1> kSequenceFields{{
    {"directory",
     &SequenceConfig::directory,
     {.range = kPathLength, .doc = "recorded sequence, relative to the board directory"}},
}};

/// The keys of each device kind; kinds without keys take only `kind`.
template <class S>
constexpr std::span<const Field<S>> kFieldsOf{};
template <>
constexpr std::span<const Field<V4l2Camera>> kFieldsOf<V4l2Camera> = kV4l2Fields;
template <>
constexpr std::span<const Field<MksCanTurntable>> kFieldsOf<MksCanTurntable> = kMksCanFields;
template <>
constexpr std::span<const Field<GpioStepDirTurntable>> kFieldsOf<GpioStepDirTurntable> =
    kGpioStepDirFields;
template <>
constexpr std::span<const Field<OdriveSpinTurntable>> kFieldsOf<OdriveSpinTurntable> =
    kOdriveSpinFields;
template <>
constexpr std::span<const Field<OdriveCanOdometry>> kFieldsOf<OdriveCanOdometry> = kOdriveCanFields;
template <>
constexpr std::span<const Field<FileStorageConfig>> kFieldsOf<FileStorageConfig> =
    kFileStorageFields;
template <>
constexpr std::span<const Field<SerialConsole>> kFieldsOf<SerialConsole> = kSerialFields;
template <>
constexpr std::span<const Field<CanConsole>> kFieldsOf<CanConsole> = kCanConsoleFields;
template <>
constexpr std::span<const Field<SocketCanBusConfig>> kFieldsOf<SocketCanBusConfig> =
    kSocketCanFields;
template <>
constexpr std::span<const Field<SlcanBusConfig>> kFieldsOf<SlcanBusConfig> = kSlcanFields;

/// Top-level tables, in check order; `budgets_ms` and `buses` are optional.
constexpr std::array<std::string_view, 8> kTopLevelTables{
    "board", "rig", "acquisition", "grid", "capacity", "budgets_ms", "buses", "devices"};
/// Device tables under [devices]; `sequence` is optional (required by replay devices).
constexpr std::array<std::string_view, 6> kDeviceTables{"camera",  "turntable", "odometry",
                                                        "storage", "console",   "sequence"};
constexpr std::array<std::string_view, 1> kCaptureSubtable{"capture"};
constexpr std::array<std::string_view, 1> kKindKey{"kind"};

/// The `kind` names of a device variant's alternatives, in variant order.
template <class V>
constexpr auto kind_names() {
  return []<std::size_t... I>(std::index_sequence<I...>) {
    return std::array<std::string_view, sizeof...(I)>{std::variant_alternative_t<I, V>::kKind...};
  }
  (std::make_index_sequence<std::variant_size_v<V>>{});
}

// ================================ Reading ================================

struct Pos {
  std::uint32_t line = 0;
  std::uint32_t column = 0;
};

Pos pos_of(const toml::source_region& region) noexcept {
  return {region.begin.line, region.begin.column};
}

using hal::config::dotted;
using hal::config::in_quotes;
using hal::config::joined;
using hal::config::shortest;
using hal::config::type_phrase;

BoardErrorCode code_of(hal::config::ValueIssue issue) noexcept {
  return hal::config::code_for(issue, {BoardErrorCode::wrong_type, BoardErrorCode::out_of_range,
                                       BoardErrorCode::invalid_value});
}

/// Collects errors and key positions while walking the parsed file.
class Reader {
 public:
  Reader(std::string file, fs::path board_dir)
      : file_(std::move(file)), board_dir_(std::move(board_dir)) {}

  void fail(BoardErrorCode code, Pos pos, std::string key, std::string message) {
    errors_.push_back(BoardError{.code = code,
                                 .file = file_,
                                 .line = pos.line,
                                 .column = pos.column,
                                 .key = std::move(key),
                                 .message = std::move(message)});
  }

  [[nodiscard]] bool failed() const noexcept { return !errors_.empty(); }

  /// The error to report: errors about keys present in the file before missing-key errors (a
  /// misspelt key gives both, and the misspelling is the cause), then the earliest in the file;
  /// ties keep the order the checks ran in.
  [[nodiscard]] BoardError first_error() const {
    const auto rank = [](const BoardError& e) {
      return std::tuple(e.code == BoardErrorCode::missing_key, e.line, e.column);
    };
    const auto it =
        std::min_element(errors_.begin(), errors_.end(),
                         [&](const auto& a, const auto& b) { return rank(a) < rank(b); });
    return *it;
  }

  [[nodiscard]] const std::string& file() const noexcept { return file_; }

  /// Where the key (or table) `key` was found; for a key never seen, where its nearest
  /// enclosing table was (the file's start, 1:1, for the root).
  [[nodiscard]] Pos where(std::string_view key) const {
    while (!key.empty()) {
      const auto it = positions_.find(key);
      if (it != positions_.end()) return it->second;
      const std::size_t dot = key.rfind('.');
      key = dot == std::string_view::npos ? std::string_view{} : key.substr(0, dot);
    }
    return Pos{1, 1};
  }

  /// Reports keys of `table` that are not in `allowed` (unknown_key at the key).
  void check_keys(const toml::table& table, std::string_view path,
                  std::span<const std::string_view> allowed, std::string_view kind = {}) {
    for (const auto& [key, node] : table) {
      const std::string_view name = key.str();
      if (std::find(allowed.begin(), allowed.end(), name) != allowed.end()) continue;
      std::string message = kind.empty() ? std::string("not in the schema")
                                         : "not allowed for kind " + in_quotes(kind);
      message += " (allowed: " + (allowed.empty() ? std::string("none") : joined(allowed)) + ")";
      fail(BoardErrorCode::unknown_key, pos_of(key.source()), dotted(path, name),
           std::move(message));
    }
  }

  /// The table `name` in `parent` (at dotted `parent_path`); nullptr when absent (missing_key if
  /// required, reported at `parent`'s header) or not a table (wrong_type).
  const toml::table* table(const toml::table& parent, std::string_view parent_path,
                           std::string_view name, bool required) {
    const std::string path = dotted(parent_path, name);
    const auto it = parent.find(name);
    if (it == parent.end()) {
      if (required) {
        fail(BoardErrorCode::missing_key, pos_of(parent.source()), path,
             "missing required table [" + path + "]");
      }
      return nullptr;
    }
    const toml::table* child = it->second.as_table();
    if (child == nullptr) {
      fail(BoardErrorCode::wrong_type, pos_of(it->first.source()), path,
           "expected a table, got " + std::string(type_phrase(it->second)));
      return nullptr;
    }
    positions_[path] = pos_of(child->source());
    return child;
  }

  /// Reads `table` (at dotted `path`) into an S per `fields`. Keys in `handled` are left to the
  /// caller; any other key is unknown. `kind` names the device kind for unknown-key messages.
  template <class S>
  S read(const toml::table& table, std::string_view path, std::span<const Field<S>> fields,
         std::span<const std::string_view> handled = {}, std::string_view kind = {}) {
    std::vector<std::string_view> allowed(handled.begin(), handled.end());
    for (const Field<S>& field : fields) allowed.push_back(field.key);
    check_keys(table, path, allowed, kind);

    S out{};
    for (const Field<S>& field : fields) {
      const std::string key = dotted(path, field.key);
      const auto it = table.find(field.key);
      if (it == table.end()) {
        if (is_required(field)) {
          std::string message =
              "missing required key (" + std::string(to_string(value_type(field)));
          if (!field.rule.unit.empty()) message += ", " + std::string(field.rule.unit);
          message += ")";
          fail(BoardErrorCode::missing_key, pos_of(table.source()), key, std::move(message));
        }
        continue;
      }
      const Pos pos = pos_of(it->first.source());
      positions_[key] = pos;
      read_value(it->second, pos, key, field, out);
    }
    return out;
  }

 private:
// GCC 12 instantiates the visitor for every alternative of Target<S>, including member types S
// does not have (e.g. std::optional<double> GridConfig::*), and then warns that such a store
// would overrun S. Those alternatives are never held, so the warning is a false positive.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Warray-bounds"
  template <class S>
  void read_value(const toml::node& node, Pos pos, const std::string& key, const Field<S>& field,
                  S& out) {
    const Rule& rule = field.rule;
    std::visit(
        [&](auto member) {
          using M = std::remove_cvref_t<decltype(out.*member)>;
          if constexpr (std::is_same_v<M, double> || std::is_same_v<M, std::optional<double>>) {
            if (const auto value = number(node, pos, key, rule)) out.*member = *value;
          } else if constexpr (std::is_same_v<M, int> || std::is_same_v<M, std::optional<int>>) {
            if (const auto value = integer(node, pos, key, rule)) out.*member = *value;
          } else if constexpr (std::is_same_v<M, std::string> ||
                               std::is_same_v<M, std::optional<std::string>>) {
            if (auto value = string(node, pos, key, rule, ValueType::string)) {
              out.*member = std::move(*value);
            }
          } else if constexpr (std::is_same_v<M, bool> || std::is_same_v<M, std::optional<bool>>) {
            if (const auto value = boolean(node, pos, key)) out.*member = *value;
          } else {
            static_assert(std::is_same_v<M, fs::path>);
            if (const auto value = string(node, pos, key, rule, ValueType::path)) {
              const fs::path written(*value);
              out.*member =
                  written.is_absolute() ? written : (board_dir_ / written).lexically_normal();
            }
          }
        },
        field.target);
  }
#pragma GCC diagnostic pop

  /// The value, or nullopt after failing with what is wrong with it.
  template <class T>
  std::optional<T> value_or_fail(hal::config::ValueResult<T> value, Pos pos,
                                 const std::string& key) {
    if (value) return std::move(*value);
    fail(code_of(value.error().issue), pos, key, std::move(value.error().message));
    return std::nullopt;
  }

  std::optional<double> number(const toml::node& node, Pos pos, const std::string& key,
                               const Rule& rule) {
    return value_or_fail(hal::config::number_value(node, rule.range), pos, key);
  }

  std::optional<bool> boolean(const toml::node& node, Pos pos, const std::string& key) {
    return value_or_fail(hal::config::boolean_value(node), pos, key);
  }

  std::optional<int> integer(const toml::node& node, Pos pos, const std::string& key,
                             const Rule& rule) {
    constexpr hal::config::Range kInt =
        hal::config::closed(std::numeric_limits<int>::min(), std::numeric_limits<int>::max());
    auto value = hal::config::integer_value(node, kInt);
    if (value && !rule.range.contains(static_cast<double>(*value))) {
      value = hal::config::integer_value(node, rule.range);  // the rule's words
    }
    if (const auto v = value_or_fail(std::move(value), pos, key)) return static_cast<int>(*v);
    return std::nullopt;
  }

  std::optional<std::string> string(const toml::node& node, Pos pos, const std::string& key,
                                    const Rule& rule, ValueType type) {
    if (node.as_string() == nullptr && type == ValueType::path) {
      fail(BoardErrorCode::wrong_type, pos, key,
           "expected a path string, got " + std::string(type_phrase(node)));
      return std::nullopt;
    }
    auto value = value_or_fail(hal::config::string_value(node, rule.range, rule.choices), pos, key);
    if (!value) return std::nullopt;
    if (rule.absolute_path && value->front() != '/') {
      fail(BoardErrorCode::invalid_value, pos, key,
           in_quotes(*value) + " (must be an absolute device path)");
      return std::nullopt;
    }
    if (rule.check != nullptr) {
      if (auto problem = rule.check(*value)) {
        fail(BoardErrorCode::invalid_value, pos, key, in_quotes(*value) + " (" + *problem + ")");
        return std::nullopt;
      }
    }
    return value;
  }

  std::string file_;
  fs::path board_dir_;
  std::vector<BoardError> errors_;
  std::map<std::string, Pos, std::less<>> positions_;
};

/// Reads the device table `devices.<name>` into the alternative of V its `kind` selects.
template <class V>
V read_device(Reader& reader, const toml::table& parent, std::string_view parent_path,
              std::string_view name) {
  const std::string path = dotted(parent_path, name);
  const toml::table* table = reader.table(parent, parent_path, name, true);
  if (table == nullptr) return V{};
  static constexpr auto kKinds = kind_names<V>();
  const std::string kind_key = path + ".kind";
  const auto it = table->find("kind");
  if (it == table->end()) {
    reader.fail(BoardErrorCode::missing_key, pos_of(table->source()), kind_key,
                "missing required key (string, one of: " + joined(kKinds) + ")");
    return V{};
  }
  const Pos kind_pos = pos_of(it->first.source());
  const auto* kind = it->second.as_string();
  if (kind == nullptr) {
    reader.fail(BoardErrorCode::wrong_type, kind_pos, kind_key,
                "expected a string, got " + std::string(type_phrase(it->second)));
    return V{};
  }
  V out{};
  bool found = false;
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    (
        [&] {
          using Kind = std::variant_alternative_t<I, V>;
          if (found || Kind::kKind != kind->get()) return;
          found = true;
          out = reader.read<Kind>(*table, path, kFieldsOf<Kind>, kKindKey, Kind::kKind);
        }(),
        ...);
  }
  (std::make_index_sequence<std::variant_size_v<V>>{});
  if (!found) {
    reader.fail(
        BoardErrorCode::invalid_value, kind_pos, kind_key,
        "unknown kind " + in_quotes(kind->get()) + " (expected one of: " + joined(kKinds) + ")");
  }
  return out;
}

// ================================ Consistency ================================

std::optional<BoardError> inconsistent(const Reader& reader, std::string key, std::string message) {
  const Pos pos = reader.where(key);
  return BoardError{.code = BoardErrorCode::inconsistent,
                    .file = reader.file(),
                    .line = pos.line,
                    .column = pos.column,
                    .key = std::move(key),
                    .message = std::move(message)};
}

std::optional<BoardError> check_consistency(const Reader& reader, const BoardConfig& config) {
  const core::StereoRig& rig = config.rig;
  const core::CapacityProfile& profile = *config.capacity;

  // 1. Sensor size = processing size x averaging.
  if (config.capture) {
    const CaptureConfig& c = *config.capture;
    if (c.sensor.width != rig.image.width * c.averaging) {
      return inconsistent(reader, "rig.capture.width_px",
                          std::to_string(c.sensor.width) + " px is not image_width_px (" +
                              std::to_string(rig.image.width) + ") x averaging (" +
                              std::to_string(c.averaging) + ")");
    }
    if (c.sensor.height != rig.image.height * c.averaging) {
      return inconsistent(reader, "rig.capture.height_px",
                          std::to_string(c.sensor.height) + " px is not image_height_px (" +
                              std::to_string(rig.image.height) + ") x averaging (" +
                              std::to_string(c.averaging) + ")");
    }
  }

  // 2. Image centres inside the processing image.
  const std::array<std::tuple<std::string_view, double, int>, 4> centres{{
      {"rig.left_centre_x_px", rig.left_centre.x_px, rig.image.width},
      {"rig.left_centre_y_px", rig.left_centre.y_px, rig.image.height},
      {"rig.right_centre_x_px", rig.right_centre.x_px, rig.image.width},
      {"rig.right_centre_y_px", rig.right_centre.y_px, rig.image.height},
  }};
  for (const auto& [key, value, side] : centres) {
    if (value >= static_cast<double>(side)) {
      return inconsistent(reader, std::string(key),
                          shortest(value) + " px lies outside the " +
                              std::to_string(rig.image.width) + "x" +
                              std::to_string(rig.image.height) + " processing image");
    }
  }

  // 3. The image fits the capacity profile.
  if (rig.image.width > profile.max_image_width) {
    return inconsistent(reader, "rig.image_width_px",
                        std::to_string(rig.image.width) + " px exceeds max_image_width " +
                            std::to_string(profile.max_image_width) + " of profile " +
                            in_quotes(profile.name));
  }
  if (rig.image.height > profile.max_image_height) {
    return inconsistent(reader, "rig.image_height_px",
                        std::to_string(rig.image.height) + " px exceeds max_image_height " +
                            std::to_string(profile.max_image_height) + " of profile " +
                            in_quotes(profile.name));
  }

  // 4. The views fit the capacity profile.
  const AcquisitionConfig& acq = config.acquisition;
  if (static_cast<std::uint32_t>(acq.views) > profile.max_views) {
    return inconsistent(reader, "acquisition.views",
                        std::to_string(acq.views) + " exceeds max_views " +
                            std::to_string(profile.max_views) + " of profile " +
                            in_quotes(profile.name));
  }

  // 5. Full 360-degree coverage.
  const double coverage_deg = acq.views * acq.step_angle_deg;
  if (std::abs(coverage_deg - 360.0) > 1e-6) {
    return inconsistent(reader, "acquisition.step_angle_deg",
                        std::to_string(acq.views) + " views x " + shortest(acq.step_angle_deg) +
                            " deg = " + shortest(coverage_deg) +
                            " deg (must be 360: step_angle_deg = 360 / views = " +
                            shortest(360.0 / acq.views) + ")");
  }

  // 6. Replay devices need a recorded sequence.
  const DevicesConfig& dev = config.devices;
  if (!dev.sequence) {
    const std::array<std::pair<std::string_view, bool>, 3> replay{{
        {"camera", std::holds_alternative<ReplayCamera>(dev.camera)},
        {"turntable", std::holds_alternative<ReplayTurntable>(dev.turntable)},
        {"odometry", std::holds_alternative<ReplayOdometry>(dev.odometry)},
    }};
    for (const auto& [device, is_replay] : replay) {
      if (!is_replay) continue;
      return inconsistent(reader, "devices.sequence",
                          "missing table [devices.sequence], required because devices." +
                              std::string(device) + ".kind is \"replay\"");
    }
  }

  // 7. Distinct nodes, lines and ids within one device.
  if (const auto* v4l2 = std::get_if<V4l2Camera>(&dev.camera); v4l2 && v4l2->left == v4l2->right) {
    return inconsistent(reader, "devices.camera.right",
                        in_quotes(v4l2->right) + " is also the left camera's node");
  }
  if (const auto* gpio = std::get_if<GpioStepDirTurntable>(&dev.turntable)) {
    std::vector<std::pair<std::string, const std::string*>> lines{
        {"devices.turntable.step_line", &gpio->step_line},
        {"devices.turntable.dir_line", &gpio->dir_line},
        {"devices.turntable.home_line", &gpio->home_line}};
    if (gpio->enable_line) lines.emplace_back("devices.turntable.enable_line", &*gpio->enable_line);
    for (std::size_t i = 0; i < lines.size(); ++i) {
      for (std::size_t j = 0; j < i; ++j) {
        if (*lines[i].second == *lines[j].second) {
          return inconsistent(reader, lines[i].first,
                              in_quotes(*lines[i].second) + " is also " + lines[j].first);
        }
      }
    }
  }
  if (const auto* odrive = std::get_if<OdriveCanOdometry>(&dev.odometry);
      odrive && odrive->left_node_id == odrive->right_node_id) {
    return inconsistent(reader, "devices.odometry.right_node_id",
                        std::to_string(odrive->right_node_id) + " is also left_node_id");
  }
  // 8. Devices name defined buses; CAN ids on one bus do not collide.
  const auto bus_names = [&] {
    std::string names;
    for (const NamedBus& b : config.buses) names += (names.empty() ? "" : ", ") + b.name;
    return names.empty() ? std::string("no [buses.<name>] tables") : "buses: " + names;
  };
  const auto undefined_bus = [&](std::string key, const std::string& bus) {
    return inconsistent(reader, std::move(key),
                        in_quotes(bus) + " is not a defined bus (" + bus_names() + ")");
  };
  const auto* mks = std::get_if<MksCanTurntable>(&dev.turntable);
  if (mks && config.find_bus(mks->bus) == nullptr) {
    return undefined_bus("devices.turntable.bus", mks->bus);
  }
  const auto* odrive_dev = std::get_if<OdriveCanOdometry>(&dev.odometry);
  if (odrive_dev && config.find_bus(odrive_dev->bus) == nullptr) {
    return undefined_bus("devices.odometry.bus", odrive_dev->bus);
  }
  if (const auto* spin = std::get_if<OdriveSpinTurntable>(&dev.turntable)) {
    // The drive base turns the robot: its wheels and heading are the ODrive odometry's.
    if (config.find_bus(spin->bus) == nullptr)
      return undefined_bus("devices.turntable.bus", spin->bus);
    if (odrive_dev == nullptr) {
      std::string message = in_quotes(kind_of(dev.odometry));
      message +=
          ", but devices.turntable.kind \"odrive-spin\" turns the drive base of "
          "[devices.odometry] kind = \"odrive-can\" (its wheels and heading)";
      return inconsistent(reader, "devices.odometry.kind", std::move(message));
    }
    if (spin->bus != odrive_dev->bus) {
      std::string message = in_quotes(spin->bus);
      message += " is not devices.odometry.bus ";
      message += in_quotes(odrive_dev->bus);
      message += " (the odrive-spin turntable drives the odometry's wheel axes)";
      return inconsistent(reader, "devices.turntable.bus", std::move(message));
    }
    if (acq.mode != AcquisitionMode::robot_turning) {
      std::string message = in_quotes(to_string(acq.mode));
      message +=
          ", but devices.turntable.kind \"odrive-spin\" turns the whole robot: mode = "
          "\"robot-turning\" (a drive base is not a camera turntable)";
      return inconsistent(reader, "acquisition.mode", std::move(message));
    }
    const double rate = spin->spin_rate_deg_per_s.value_or(acq.speed_deg_per_s);
    if (spin->min_rate_deg_per_s && *spin->min_rate_deg_per_s > rate) {
      std::string message = shortest(*spin->min_rate_deg_per_s);
      message += " deg/s exceeds the spin rate (";
      message += shortest(rate);
      message += spin->spin_rate_deg_per_s ? " deg/s, spin_rate_deg_per_s)"
                                           : " deg/s, acquisition.speed_deg_per_s)";
      return inconsistent(reader, "devices.turntable.min_rate_deg_per_s", std::move(message));
    }
    if (spin->tolerance_deg && spin->slowdown_band_deg &&
        *spin->slowdown_band_deg < *spin->tolerance_deg) {
      std::string message = shortest(*spin->slowdown_band_deg);
      message += " deg is narrower than tolerance_deg (";
      message += shortest(*spin->tolerance_deg);
      message += " deg)";
      return inconsistent(reader, "devices.turntable.slowdown_band_deg", std::move(message));
    }
  }
  const auto* can_console = std::get_if<CanConsole>(&dev.console);
  if (can_console && config.find_bus(can_console->bus) == nullptr) {
    return undefined_bus("devices.console.bus", can_console->bus);
  }
  if (can_console && mks && mks->bus == can_console->bus) {
    for (const auto& [key, id] : {std::pair{"devices.console.tx_id", can_console->tx_id},
                                  std::pair{"devices.console.rx_id", can_console->rx_id}}) {
      if (id == mks->node_id) {
        return inconsistent(
            reader, key,
            std::to_string(id) + " is the turntable's node_id on bus " + in_quotes(mks->bus));
      }
    }
  }
  if (can_console && odrive_dev && odrive_dev->bus == can_console->bus) {
    // CANSimple frame ids are node_id << 5 | command.
    for (const auto& [key, id] : {std::pair{"devices.console.tx_id", can_console->tx_id},
                                  std::pair{"devices.console.rx_id", can_console->rx_id}}) {
      if (id >> 5 == odrive_dev->left_node_id || id >> 5 == odrive_dev->right_node_id) {
        return inconsistent(reader, key,
                            std::to_string(id) + " is a CANSimple id of an odometry node on bus " +
                                in_quotes(odrive_dev->bus));
      }
    }
  }
  if (mks && odrive_dev && mks->bus == odrive_dev->bus) {
    // CANSimple frame ids are node_id << 5 | command.
    for (const auto& [key, node] : {std::pair{"left_node", odrive_dev->left_node_id},
                                    std::pair{"right_node", odrive_dev->right_node_id}}) {
      if (mks->node_id >> 5 == node) {
        return inconsistent(
            reader, "devices.turntable.node_id",
            std::to_string(mks->node_id) + " collides on bus " + in_quotes(mks->bus) +
                " with the ODrive frames of devices.odometry." + key + " " + std::to_string(node) +
                " (ids " + std::to_string(node * 32) + "-" + std::to_string(node * 32 + 31) + ")");
      }
    }
  }
  for (const NamedBus& b : config.buses) {
    const auto* slcan = std::get_if<SlcanBusConfig>(&b.bus);
    if (slcan == nullptr || !slcan->bitrate) continue;
    constexpr std::array<int, 9> kRates{10'000,  20'000,  50'000,  100'000,  125'000,
                                        250'000, 500'000, 800'000, 1'000'000};
    if (std::find(kRates.begin(), kRates.end(), *slcan->bitrate) == kRates.end()) {
      return inconsistent(reader, "buses." + b.name + ".bitrate",
                          std::to_string(*slcan->bitrate) +
                              " is not a LAWICEL rate (10000, 20000, 50000, 100000, 125000, "
                              "250000, 500000, 800000, 1000000)");
    }
  }
  if (odrive_dev) {
    for (const auto& [key, sign] : {std::pair{"left_sign", odrive_dev->left_sign},
                                    std::pair{"right_sign", odrive_dev->right_sign}}) {
      if (sign && *sign == 0) {
        return inconsistent(reader, std::string("devices.odometry.") + key, "0 (must be +1 or -1)");
      }
    }
  }

  // 9. The camera's capture holds the averaged region.
  if (const auto* v4l2 = std::get_if<V4l2Camera>(&dev.camera)) {
    const int averaging = config.capture ? config.capture->averaging : 1;
    const std::array<std::tuple<const char*, const std::optional<int>*, int>, 2> sides{{
        {"devices.camera.capture_width_px", &v4l2->capture_width_px, rig.image.width},
        {"devices.camera.capture_height_px", &v4l2->capture_height_px, rig.image.height},
    }};
    for (const auto& [key, value, side] : sides) {
      if (*value && **value < side * averaging) {
        return inconsistent(reader, key,
                            std::to_string(**value) + " px is smaller than the rig image (" +
                                std::to_string(side) + " px) x averaging (" +
                                std::to_string(averaging) + ")");
      }
    }
  }

  if (const auto* can = std::get_if<CanConsole>(&dev.console); can && can->tx_id == can->rx_id) {
    return inconsistent(reader, "devices.console.rx_id",
                        std::to_string(can->rx_id) + " is also tx_id");
  }
  return std::nullopt;
}

// ================================ The whole file ================================

std::expected<BoardConfig, BoardError> build(const toml::table& root, Reader& reader,
                                             const fs::path& file, const fs::path& board_dir) {
  reader.check_keys(root, "", kTopLevelTables);

  BoardInfo info;
  if (const auto* t = reader.table(root, "", "board", true)) {
    info = reader.read<BoardInfo>(*t, "board", kBoardFields);
  }

  RigFile rig;
  std::optional<CaptureFile> capture;
  if (const auto* t = reader.table(root, "", "rig", true)) {
    rig = reader.read<RigFile>(*t, "rig", kRigFields, kCaptureSubtable);
    if (const auto* c = reader.table(*t, "rig", "capture", false)) {
      capture = reader.read<CaptureFile>(*c, "rig.capture", kCaptureFields);
    }
  }

  AcquisitionFile acquisition;
  if (const auto* t = reader.table(root, "", "acquisition", true)) {
    acquisition = reader.read<AcquisitionFile>(*t, "acquisition", kAcquisitionFields);
  }

  GridConfig grid;
  if (const auto* t = reader.table(root, "", "grid", true)) {
    grid = reader.read<GridConfig>(*t, "grid", kGridFields);
  }

  CapacityFile capacity;
  if (const auto* t = reader.table(root, "", "capacity", true)) {
    capacity = reader.read<CapacityFile>(*t, "capacity", kCapacityFields);
  }

  BudgetsFile budgets;
  if (const auto* t = reader.table(root, "", "budgets_ms", false)) {
    budgets = reader.read<BudgetsFile>(*t, "budgets_ms", kBudgetFields);
  }

  std::vector<NamedBus> buses;
  if (const auto* t = reader.table(root, "", "buses", false)) {
    for (const auto& [key, node] : *t) {
      const std::string name(key.str());
      if (auto problem = check_bus_name(name); problem || name.size() > 32) {
        reader.fail(BoardErrorCode::invalid_value, pos_of(key.source()), dotted("buses", name),
                    in_quotes(name) + " (" +
                        (problem ? *problem : std::string("at most 32 characters")) + ")");
        continue;
      }
      buses.push_back(NamedBus{name, read_device<BusConfig>(reader, *t, "buses", name)});
    }
    std::sort(buses.begin(), buses.end(),
              [](const NamedBus& a, const NamedBus& b) { return a.name < b.name; });
  }

  DevicesConfig devices;
  if (const auto* t = reader.table(root, "", "devices", true)) {
    reader.check_keys(*t, "devices", kDeviceTables);
    devices.camera = read_device<CameraConfig>(reader, *t, "devices", "camera");
    devices.turntable = read_device<TurntableConfig>(reader, *t, "devices", "turntable");
    devices.odometry = read_device<OdometryConfig>(reader, *t, "devices", "odometry");
    devices.storage = read_device<StorageConfig>(reader, *t, "devices", "storage");
    devices.console = read_device<ConsoleConfig>(reader, *t, "devices", "console");
    if (const auto* s = reader.table(*t, "devices", "sequence", false)) {
      devices.sequence = reader.read<SequenceConfig>(*s, "devices.sequence", kSequenceFields);
    }
  }

  if (reader.failed()) return std::unexpected(reader.first_error());

  BoardConfig config;
  config.directory = board_dir;
  config.file = file;
  config.board = std::move(info);
  config.rig = core::StereoRig{
      .image = {rig.image_width_px, rig.image_height_px},
      .pixel_width_mm = rig.pixel_width_mm,
      .pixel_height_mm = rig.pixel_height_mm,
      .focal_length_mm = rig.focal_length_mm,
      .baseline_mm = rig.baseline_in * kMmPerInch,
      .camera_height_mm = rig.camera_height_in * kMmPerInch,
      .left_centre = {rig.left_centre_x_px, rig.left_centre_y_px},
      .right_centre = {rig.right_centre_x_px, rig.right_centre_y_px},
  };
  if (capture) {
    config.capture = CaptureConfig{.sensor = {capture->width_px, capture->height_px},
                                   .averaging = capture->averaging};
  }
  config.acquisition = AcquisitionConfig{
      .mode = acquisition.mode == "robot-turning" ? AcquisitionMode::robot_turning
                                                  : AcquisitionMode::turntable,
      .views = acquisition.views,
      .step_angle_deg = acquisition.step_angle_deg,
      .speed_deg_per_s = acquisition.speed_deg_per_s,
      .angle_accuracy_deg = acquisition.angle_accuracy_deg,
  };
  config.grid = grid;
  // The schema admitted only names from core::kCapacityProfiles, so the lookup succeeds.
  const auto profile = core::find_capacity_profile(capacity.profile);
  if (!profile) {
    const Pos pos = reader.where("capacity.profile");
    return std::unexpected(
        BoardError{.code = BoardErrorCode::invalid_value,
                   .file = reader.file(),
                   .line = pos.line,
                   .column = pos.column,
                   .key = "capacity.profile",
                   .message = "unknown capacity profile " + in_quotes(capacity.profile)});
  }
  config.capacity = *profile;
  for (std::size_t i = 0; i < core::kStageCount; ++i) {
    const auto member = std::get<std::optional<double> BudgetsFile::*>(kBudgetFields[i].target);
    if (const std::optional<double>& ms = budgets.*member) {
      config.budgets.budget_ns[i] = static_cast<std::uint64_t>(std::llround(*ms * 1e6));
    }
  }
  config.buses = std::move(buses);
  config.devices = std::move(devices);
  // Derived members: the bus endpoints devices use, and millimetres for the boot report.
  if (auto* mks = std::get_if<MksCanTurntable>(&config.devices.turntable)) {
    if (const NamedBus* bus = config.find_bus(mks->bus))
      mks->can_interface = bus_endpoint(bus->bus);
  }
  if (auto* spin = std::get_if<OdriveSpinTurntable>(&config.devices.turntable)) {
    if (const NamedBus* bus = config.find_bus(spin->bus))
      spin->can_interface = bus_endpoint(bus->bus);
  }
  if (auto* console = std::get_if<CanConsole>(&config.devices.console)) {
    if (const NamedBus* bus = config.find_bus(console->bus))
      console->can_interface = bus_endpoint(bus->bus);
  }
  if (auto* odrive = std::get_if<OdriveCanOdometry>(&config.devices.odometry)) {
    if (const NamedBus* bus = config.find_bus(odrive->bus)) {
      odrive->can_interface = bus_endpoint(bus->bus);
    }
    odrive->wheel_radius_mm = odrive->wheel_radius_m * 1000.0;
    odrive->track_width_mm = odrive->wheel_base_m * 1000.0;
  }

  if (auto error = check_consistency(reader, config)) return std::unexpected(std::move(*error));
  return config;
}

// ================================ The key reference ================================

std::string choices_text(std::span<const std::string_view> choices) { return joined(choices); }

template <class S>
void list_fields(std::vector<KeyInfo>& out, std::string_view path,
                 std::span<const Field<S>> fields) {
  for (const Field<S>& field : fields) {
    out.push_back(KeyInfo{.key = dotted(path, field.key),
                          .type = value_type(field),
                          .required = is_required(field),
                          .range = field.rule.range,
                          .choices = choices_text(field.rule.choices),
                          .unit = field.rule.unit,
                          .doc = field.rule.doc});
  }
}

template <class V>
void list_device(std::vector<KeyInfo>& out, const std::string& path) {
  static constexpr auto kKinds = kind_names<V>();
  out.push_back(KeyInfo{.key = path + ".kind",
                        .type = ValueType::string,
                        .required = true,
                        .range = kNameLength,
                        .choices = joined(kKinds),
                        .doc = "device kind; selects the keys below"});
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    (list_fields<std::variant_alternative_t<I, V>>(
         out, path + "[" + std::string(std::variant_alternative_t<I, V>::kKind) + "]",
         kFieldsOf<std::variant_alternative_t<I, V>>),
     ...);
  }
  (std::make_index_sequence<std::variant_size_v<V>>{});
}

}  // namespace

std::vector<KeyInfo> board_schema() {
  std::vector<KeyInfo> out;
  list_fields<BoardInfo>(out, "board", kBoardFields);
  list_fields<RigFile>(out, "rig", kRigFields);
  list_fields<CaptureFile>(out, "rig.capture", kCaptureFields);
  list_fields<AcquisitionFile>(out, "acquisition", kAcquisitionFields);
  list_fields<GridConfig>(out, "grid", kGridFields);
  list_fields<CapacityFile>(out, "capacity", kCapacityFields);
  list_fields<BudgetsFile>(out, "budgets_ms", kBudgetFields);
  list_device<BusConfig>(out, "buses.<name>");
  list_device<CameraConfig>(out, "devices.camera");
  list_device<TurntableConfig>(out, "devices.turntable");
  list_device<OdometryConfig>(out, "devices.odometry");
  list_device<StorageConfig>(out, "devices.storage");
  list_device<ConsoleConfig>(out, "devices.console");
  list_fields<SequenceConfig>(out, "devices.sequence", kSequenceFields);
  return out;
}

std::expected<BoardConfig, BoardError> parse_board(std::string_view text, const fs::path& file,
                                                   const fs::path& board_dir) {
  const std::string file_name = file.string();
  toml::table root;
  try {
    root = toml::parse(text, std::string_view(file_name));
  } catch (const toml::parse_error& error) {
    return std::unexpected(BoardError{.code = BoardErrorCode::parse_error,
                                      .file = file_name,
                                      .line = error.source().begin.line,
                                      .column = error.source().begin.column,
                                      .key = {},
                                      .message = std::string(error.description())});
  }
  Reader reader(file_name, board_dir);
  return build(root, reader, file, board_dir);
}

std::expected<BoardConfig, BoardError> load_board(const fs::path& board_dir) {
  const fs::path file = board_dir / "board.toml";
  const auto not_found = [&](std::string message) {
    return std::unexpected(BoardError{.code = BoardErrorCode::file_not_found,
                                      .file = file.string(),
                                      .line = 0,
                                      .column = 0,
                                      .key = {},
                                      .message = std::move(message)});
  };
  std::error_code ec;
  if (!fs::is_directory(board_dir, ec)) {
    return not_found("no board directory " + in_quotes(board_dir.string()));
  }
  if (!fs::is_regular_file(file, ec)) return not_found("the board directory has no board.toml");
  std::ifstream in(file, std::ios::binary);
  if (!in) return not_found("cannot open the file for reading");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return not_found("cannot read the file");
  return parse_board(text.view(), file, board_dir);
}

}  // namespace marvel::boards
