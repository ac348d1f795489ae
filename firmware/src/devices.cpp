// Opening a board's devices: replay, V4L2, MKS CAN, GPIO step/dir, ODrive CAN.
#include "devices.hpp"

#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <utility>
#include <variant>

#include "marvel/drivers/fd_console_link.hpp"
#include "marvel/drivers/monotonic_clock.hpp"
#include "marvel/drivers/v4l2/v4l2_stereo_camera.hpp"
#include "marvel/hal/clock.hpp"
#include "marvel/sim/sequence/replay.hpp"
#include "marvel/sim/sequence/sequence_reader.hpp"
#include "marvel/sim/sim_clock.hpp"

// MARVEL_HAVE_CAN_DRIVERS / MARVEL_HAVE_GPIO_DRIVERS: set by firmware/CMakeLists.txt when
// marvel_drivers holds those drivers' sources.
#if MARVEL_HAVE_CAN_DRIVERS
#include "marvel/drivers/can/can_console_link.hpp"
#include "marvel/drivers/can/can_router.hpp"
#include "marvel/drivers/can/mks_turntable.hpp"
#include "marvel/drivers/can/odrive_odometry.hpp"
#include "marvel/drivers/can/odrive_spin_turntable.hpp"
#include "marvel/drivers/can/open_can_bus.hpp"
#endif
#if MARVEL_HAVE_GPIO_DRIVERS
#include "marvel/drivers/gpio/step_dir_turntable.hpp"
#endif

namespace marvel::firmware {
namespace {

namespace v4l2 = drivers::v4l2;

std::unexpected<DeviceError> failure(std::string key, hal::Error code, std::string message) {
  return std::unexpected(DeviceError{std::move(key), code, std::move(message)});
}

[[maybe_unused]] std::unexpected<DeviceError> not_built(std::string key, std::string_view kind) {
  return failure(
      std::move(key), hal::Error::not_supported,
      "driver not built: this firmware was compiled without the " + std::string(kind) + " driver");
}

std::string size_text(core::ImageSize s) {
  return std::to_string(s.width) + "x" + std::to_string(s.height);
}

}  // namespace

std::string DeviceError::describe() const {
  return key + ": " + std::string(hal::to_string(code)) + ": " + message;
}

struct DeviceSet::Backing {
  std::unique_ptr<v4l2::V4l2System> v4l2_system;
  std::shared_ptr<sim::ReplaySession> replay;
#if MARVEL_HAVE_CAN_DRIVERS
  struct Bus {
    std::unique_ptr<drivers::can::LoopbackBus> loopback;
    std::unique_ptr<drivers::can::CanBus> bus;
    std::unique_ptr<drivers::can::CanRouter> router;
  };
  std::map<std::string, Bus, std::less<>> buses;
#endif
};

DeviceSet::DeviceSet() : backing_(std::make_unique<Backing>()) {}

DeviceSet::~DeviceSet() {
  // Devices first, then what they run on.
  odometry_.reset();
  turntable_.reset();
  camera_.reset();
  backing_.reset();
}

std::string DeviceSet::camera_detail() const {
  const auto* camera = dynamic_cast<const v4l2::V4l2StereoCamera*>(camera_.get());
  if (camera == nullptr) return {};
  const v4l2::V4l2Counters& c = camera->detailed_counters();
  std::string out;
  if (const auto side = camera->stalled()) {
    char seconds[32];
    std::snprintf(seconds, sizeof seconds, "%g",
                  static_cast<double>(camera->config().stall_timeout_ns) / 1e9);
    out = std::string(to_string(*side)) + " camera stalled: no frame for " + seconds + " s; ";
  }
  for (const v4l2::Side side : {v4l2::Side::left, v4l2::Side::right}) {
    const v4l2::SideCounters& s = c.side[static_cast<std::size_t>(side)];
    if (!out.empty() && !out.ends_with("; ")) out += "; ";
    out += std::string(to_string(side)) + " frames " + std::to_string(s.frames) + " errors " +
           std::to_string(s.error_frames + s.short_frames) + " gaps " +
           std::to_string(s.sequence_gaps) + " idle gaps " + std::to_string(s.idle_gaps) +
           " unpaired " + std::to_string(s.unpaired) + " stale " + std::to_string(s.stale) +
           " eintr " + std::to_string(s.interrupted) + " stalls " + std::to_string(s.stalls);
  }
  return out;
}

std::string DeviceSet::turntable_detail() const {
#if MARVEL_HAVE_CAN_DRIVERS
  const auto* mks = dynamic_cast<const drivers::can::MksTurntable*>(turntable_.get());
  if (mks == nullptr) return {};
  const drivers::can::MksTurntableCounters& c = mks->counters();
  return "CAN bus " + std::string(drivers::can::to_string(mks->bus_state())) + "; bus-off " +
         std::to_string(c.bus_off) + ", error-passive " + std::to_string(c.error_passive) +
         ", timeouts " + std::to_string(c.timeouts) + ", send failures " +
         std::to_string(c.send_failures) + ", replies " + std::to_string(c.replies);
#else
  return {};
#endif
}

std::expected<v4l2::V4l2CameraConfig, DeviceError> v4l2_config(const boards::BoardConfig& board,
                                                               const boards::V4l2Camera& camera) {
  v4l2::V4l2CameraConfig config;
  auto left = v4l2::parse_selector(camera.left);
  if (!left) return failure("devices.camera.left", hal::Error::invalid_argument, left.error());
  auto right = v4l2::parse_selector(camera.right);
  if (!right) return failure("devices.camera.right", hal::Error::invalid_argument, right.error());
  auto format = v4l2::parse_pixel_format(camera.pixel_format);
  if (!format) {
    return failure("devices.camera.pixel_format", hal::Error::invalid_argument, format.error());
  }
  config.left = std::move(*left);
  config.right = std::move(*right);
  config.pixel_format = *format;
  config.processing = board.rig.image;
  config.averaging = board.capture ? board.capture->averaging : 1;
  const core::ImageSize region{board.rig.image.width * config.averaging,
                               board.rig.image.height * config.averaging};
  config.capture = {camera.capture_width_px.value_or(region.width),
                    camera.capture_height_px.value_or(region.height)};
  if (camera.frame_period_s) config.frame_period_ns = hal::seconds_to_ns(*camera.frame_period_s);
  if (camera.stall_timeout_s) config.stall_timeout_ns = hal::seconds_to_ns(*camera.stall_timeout_s);
  if (camera.buffers) config.buffer_count = static_cast<std::uint32_t>(*camera.buffers);
  if (camera.input) config.input = *camera.input;
  return config;
}

namespace {

using OpenResult = std::expected<void, DeviceError>;

std::string describe_node(const v4l2::NodeInfo& n) {
  return n.path + " (driver " + n.driver + ", card " + n.card + ", bus_info " + n.bus_info + ", " +
         std::string(to_string(n.geometry.format)) + " " + size_text(n.geometry.capture) +
         " bytesperline " + std::to_string(n.geometry.bytes_per_line) + ", " +
         std::to_string(n.buffers) + " buffers" +
         (n.dv_timings ? (n.dv_timings_locked ? ", DV timings set" : ", DV timings (no signal)")
                       : "") +
         ")";
}

#if MARVEL_HAVE_CAN_DRIVERS
/// The ODrive odometry's settings from the board (also the wheels an odrive-spin turntable
/// drives).
drivers::can::OdriveOdometryConfig odometry_config(const boards::OdriveCanOdometry& odrive) {
  drivers::can::OdriveOdometryConfig config;
  config.left_node = static_cast<std::uint8_t>(odrive.left_node_id);
  config.right_node = static_cast<std::uint8_t>(odrive.right_node_id);
  config.wheel_radius_m = odrive.wheel_radius_m;
  config.wheel_base_m = odrive.wheel_base_m;
  config.left_sign = odrive.left_sign.value_or(config.left_sign);
  config.right_sign = odrive.right_sign.value_or(config.right_sign);
  config.stale_timeout_s = odrive.stale_timeout_s.value_or(config.stale_timeout_s);
  config.request_period_s = odrive.request_period_s.value_or(config.request_period_s);
  return config;
}

/// The router of bus `name`, opening the bus the first time.
std::expected<drivers::can::CanRouter*, DeviceError> router_for(DeviceSet::Backing& backing,
                                                                const boards::BoardConfig& board,
                                                                const std::string& name) {
  namespace can = drivers::can;
  if (auto it = backing.buses.find(name); it != backing.buses.end()) {
    return it->second.router.get();
  }
  const std::string key = "buses." + name;
  const boards::NamedBus* named = board.find_bus(name);
  if (named == nullptr) return failure(key, hal::Error::invalid_argument, "no such bus");
  can::CanBusConfig config;
  DeviceSet::Backing::Bus bus;
  if (const auto* s = std::get_if<boards::SocketCanBusConfig>(&named->bus)) {
    config.kind = can::CanBusKind::socketcan;
    config.socketcan.interface = s->can_interface;
    if (s->bitrate) config.socketcan.bitrate = static_cast<std::uint32_t>(*s->bitrate);
  } else if (const auto* l = std::get_if<boards::SlcanBusConfig>(&named->bus)) {
    config.kind = can::CanBusKind::slcan;
    config.slcan.tty = l->tty;
    if (l->bitrate) config.slcan.bitrate = static_cast<std::uint32_t>(*l->bitrate);
    if (l->serial_baud) config.slcan.serial_baud = static_cast<unsigned>(*l->serial_baud);
  } else {
    config.kind = can::CanBusKind::loopback;
    bus.loopback = std::make_unique<can::LoopbackBus>();
  }
  auto opened = can::open_can_bus(config, bus.loopback.get());
  if (!opened) {
    return failure(key, opened.error(),
                   "cannot open " + std::string(can::to_string(config.kind)) + " bus " +
                       boards::bus_endpoint(named->bus));
  }
  bus.bus = std::move(*opened);
  bus.router = std::make_unique<can::CanRouter>(*bus.bus);
  auto* router = bus.router.get();
  backing.buses.emplace(name, std::move(bus));
  return router;
}
#endif

}  // namespace

std::expected<std::unique_ptr<DeviceSet>, DeviceError> open_devices(
    const boards::BoardConfig& board) {
  auto set = std::make_unique<DeviceSet>();
  DeviceSet::Backing& backing = *set->backing_;
  const boards::DevicesConfig& dev = board.devices;
  const bool replay = std::holds_alternative<boards::ReplayCamera>(dev.camera) ||
                      std::holds_alternative<boards::ReplayTurntable>(dev.turntable) ||
                      std::holds_alternative<boards::ReplayOdometry>(dev.odometry);
  if (replay) {
    set->clock_ = std::make_unique<sim::SimClock>(1'000'000'000);
  } else {
    set->clock_ = std::make_unique<drivers::MonotonicClock>();
  }
  hal::Clock& clock = *set->clock_;

  if (replay) {
    // The loader guarantees [devices.sequence] for replay devices.
    const std::filesystem::path dir = dev.sequence ? dev.sequence->directory : "";
    auto sequence = sim::read_sequence(dir);
    if (!sequence) {
      return failure("devices.sequence.directory", hal::Error::not_found,
                     sequence.error().describe());
    }
    if (sequence->header.rig.image != board.rig.image) {
      return failure("devices.sequence.directory", hal::Error::invalid_argument,
                     dir.string() + ": images are " + size_text(sequence->header.rig.image) +
                         ", the board's rig is " + size_text(board.rig.image));
    }
    const std::size_t views = sequence->views.size();
    sim::ReplayConfig config;
    config.speed_deg_per_s = board.acquisition.speed_deg_per_s;
    config.view_tolerance_deg = board.acquisition.angle_accuracy_deg;
    auto session = sim::ReplaySession::open(std::move(*sequence), clock, config);
    if (!session) {
      return failure("devices.sequence.directory", hal::Error::invalid_argument,
                     session.error().describe());
    }
    backing.replay = std::move(*session);
    set->descriptions_.push_back("sequence: " + dir.string() + " (" + std::to_string(views) +
                                 " recorded views)");
  }

  // Camera.
  if (std::holds_alternative<boards::ReplayCamera>(dev.camera)) {
    set->camera_ = std::make_unique<sim::ReplayStereoCamera>(backing.replay);
    set->descriptions_.push_back("camera: replay of the recorded images, " +
                                 size_text(set->camera_->image_size()));
  } else if (const auto* cam = std::get_if<boards::V4l2Camera>(&dev.camera)) {
    auto config = v4l2_config(board, *cam);
    if (!config) return std::unexpected(config.error());
    backing.v4l2_system = v4l2::make_kernel_system();
    auto camera = v4l2::V4l2StereoCamera::open(*config, *backing.v4l2_system, clock);
    if (!camera) {
      const char* key =
          camera.error().side == v4l2::Side::left ? "devices.camera.left" : "devices.camera.right";
      return failure(
          key, camera.error().code,
          std::string(to_string(camera.error().side)) + " camera: " + camera.error().message);
    }
    set->descriptions_.push_back("camera: v4l2 left " +
                                 describe_node((*camera)->node(v4l2::Side::left)) + "; right " +
                                 describe_node((*camera)->node(v4l2::Side::right)));
    set->camera_ = std::move(*camera);
  }

  // Turntable. An odrive-spin turntable drives the odometry's axes and reads its heading: it is
  // opened after the odometry (below), its description keeps this place in the list.
  const std::size_t turntable_line = set->descriptions_.size();
  if (std::holds_alternative<boards::OdriveSpinTurntable>(dev.turntable)) {
    // Opened after the odometry.
  } else if (std::holds_alternative<boards::ReplayTurntable>(dev.turntable)) {
    set->turntable_ = std::make_unique<sim::ReplayTurntable>(backing.replay);
    set->descriptions_.push_back("turntable: replay of the recorded angles");
  } else if (const auto* mks = std::get_if<boards::MksCanTurntable>(&dev.turntable)) {
#if MARVEL_HAVE_CAN_DRIVERS
    drivers::can::MksTurntableConfig config;
    config.node_id = static_cast<std::uint16_t>(mks->node_id);
    if (mks->pulses_per_rev)
      config.pulses_per_rev = static_cast<std::uint32_t>(*mks->pulses_per_rev);
    if (mks->gear_ratio) config.gear_ratio = *mks->gear_ratio;
    if (mks->speed) config.speed_rpm = static_cast<std::uint16_t>(*mks->speed);
    if (mks->acceleration) config.acceleration = static_cast<std::uint8_t>(*mks->acceleration);
    if (mks->home_timeout_s) config.home_timeout_s = *mks->home_timeout_s;
    if (mks->move_timeout_s) config.move_timeout_s = *mks->move_timeout_s;
    if (mks->reply_timeout_s) config.reply_timeout_s = *mks->reply_timeout_s;
    if (mks->position_mode) {
      config.position_mode = *mks->position_mode == "axis" ? drivers::can::MksPositionMode::axis
                                                           : drivers::can::MksPositionMode::pulses;
    }
    if (const std::string_view bad = config.invalid_field(); !bad.empty()) {
      return failure("devices.turntable." + std::string(bad), hal::Error::invalid_argument,
                     "out of the MKS driver's range");
    }
    auto router = router_for(backing, board, mks->bus);
    if (!router) return std::unexpected(router.error());
    auto turntable = drivers::can::MksTurntable::open(**router, config);
    if (!turntable) {
      return failure("devices.turntable", turntable.error(),
                     "MKS drive " + std::to_string(mks->node_id) + " on " + mks->can_interface);
    }
    set->turntable_ = std::move(*turntable);
    set->descriptions_.push_back("turntable: mks-can node " + std::to_string(mks->node_id) +
                                 " on bus " + mks->bus + " (" + mks->can_interface + ")");
#else
    (void)mks;
    return not_built("devices.turntable", "MKS CAN turntable");
#endif
  } else if (const auto* gpio = std::get_if<boards::GpioStepDirTurntable>(&dev.turntable)) {
#if MARVEL_HAVE_GPIO_DRIVERS
    drivers::gpio::StepDirTurntableConfig config;
    config.chip = gpio->chip;
    config.step_line = gpio->step_line;
    config.dir_line = gpio->dir_line;
    config.home_line = gpio->home_line;
    config.enable_line = gpio->enable_line.value_or("");
    config.steps_per_rev = static_cast<std::uint32_t>(gpio->steps_per_rev);
    config.home_active_low = gpio->home_active_low.value_or(config.home_active_low);
    config.enable_active_low = gpio->enable_active_low.value_or(config.enable_active_low);
    config.dir_high_is_ccw = gpio->dir_high_is_ccw.value_or(config.dir_high_is_ccw);
    config.home_ccw = gpio->home_ccw.value_or(config.home_ccw);
    config.gear_ratio = gpio->gear_ratio.value_or(config.gear_ratio);
    config.max_step_rate_hz = gpio->max_step_rate_hz.value_or(config.max_step_rate_hz);
    config.ramp_steps_per_s2 = gpio->ramp.value_or(config.ramp_steps_per_s2);
    config.start_step_rate_hz = gpio->start_step_rate_hz.value_or(config.start_step_rate_hz);
    config.homing_step_rate_hz = gpio->homing_step_rate_hz.value_or(config.homing_step_rate_hz);
    config.home_angle_deg = gpio->home_angle_deg.value_or(config.home_angle_deg);
    config.max_home_travel_deg = gpio->max_home_travel_deg.value_or(config.max_home_travel_deg);
    config.home_timeout_s = gpio->home_timeout_s.value_or(config.home_timeout_s);
    config.move_timeout_s = gpio->move_timeout_s.value_or(config.move_timeout_s);
    if (const std::string_view bad = config.invalid_field(); !bad.empty()) {
      return failure("devices.turntable." + std::string(bad), hal::Error::invalid_argument,
                     "out of the step/dir driver's range");
    }
    auto turntable = drivers::gpio::StepDirTurntable::open_gpiod(config, clock);
    if (!turntable) {
      return failure("devices.turntable", turntable.error(),
                     "GPIO chip " + gpio->chip + ", lines " + gpio->step_line + "/" +
                         gpio->dir_line + "/" + gpio->home_line);
    }
    set->turntable_ = std::move(*turntable);
    set->descriptions_.push_back("turntable: gpio-stepdir chip " + gpio->chip + ", step " +
                                 gpio->step_line + ", dir " + gpio->dir_line + ", home " +
                                 gpio->home_line);
#else
    (void)gpio;
    return not_built("devices.turntable", "GPIO step/dir turntable");
#endif
  }

  // Odometry.
  if (std::holds_alternative<boards::ReplayOdometry>(dev.odometry)) {
    set->odometry_ = std::make_unique<sim::ReplayOdometry>(backing.replay);
    set->descriptions_.push_back("odometry: replay of the recorded poses");
  } else if (const auto* odrive = std::get_if<boards::OdriveCanOdometry>(&dev.odometry)) {
#if MARVEL_HAVE_CAN_DRIVERS
    const drivers::can::OdriveOdometryConfig config = odometry_config(*odrive);
    if (const std::string_view bad = config.invalid_field(); !bad.empty()) {
      return failure("devices.odometry." + std::string(bad), hal::Error::invalid_argument,
                     "out of the ODrive driver's range");
    }
    auto router = router_for(backing, board, odrive->bus);
    if (!router) return std::unexpected(router.error());
    auto odometry = drivers::can::OdriveOdometry::open(**router, clock, config);
    if (!odometry) {
      return failure("devices.odometry", odometry.error(),
                     "ODrive nodes " + std::to_string(odrive->left_node_id) + "/" +
                         std::to_string(odrive->right_node_id) + " on " + odrive->can_interface);
    }
    set->odometry_ = std::move(*odometry);
    set->descriptions_.push_back("odometry: odrive-can nodes " +
                                 std::to_string(odrive->left_node_id) + "/" +
                                 std::to_string(odrive->right_node_id) + " on bus " + odrive->bus +
                                 " (" + odrive->can_interface + ")");
#else
    (void)odrive;
    return not_built("devices.odometry", "ODrive CAN odometry");
#endif
  } else {
    set->descriptions_.push_back("odometry: none");
  }

  // The drive base as the turntable (the loader checked: odrive-can odometry on the same bus).
  if (const auto* spin = std::get_if<boards::OdriveSpinTurntable>(&dev.turntable)) {
#if MARVEL_HAVE_CAN_DRIVERS
    const auto* odrive = std::get_if<boards::OdriveCanOdometry>(&dev.odometry);
    hal::Odometry* odometry = set->odometry_.get();  // the OdriveOdometry opened above
    if (odrive == nullptr || odometry == nullptr) {
      return failure("devices.odometry.kind", hal::Error::invalid_argument,
                     "the odrive-spin turntable needs the odrive-can odometry");
    }
    drivers::can::OdriveSpinTurntableConfig config;
    config.base = odometry_config(*odrive);
    config.direction = spin->direction.value_or("ccw") == "cw" ? -1 : 1;
    config.spin_rate_deg_per_s =
        spin->spin_rate_deg_per_s.value_or(board.acquisition.speed_deg_per_s);
    config.tolerance_deg = spin->tolerance_deg.value_or(config.tolerance_deg);
    config.slowdown_band_deg = spin->slowdown_band_deg.value_or(config.slowdown_band_deg);
    config.min_rate_deg_per_s = spin->min_rate_deg_per_s.value_or(
        std::min(config.min_rate_deg_per_s, config.spin_rate_deg_per_s));
    config.move_timeout_s = spin->move_timeout_s.value_or(config.move_timeout_s);
    config.home_timeout_s = spin->home_timeout_s.value_or(config.home_timeout_s);
    config.command_period_s = spin->command_period_s.value_or(config.command_period_s);
    config.heartbeat_timeout_s = spin->heartbeat_timeout_s.value_or(config.heartbeat_timeout_s);
    config.closed_loop_grace_s = spin->closed_loop_grace_s.value_or(config.closed_loop_grace_s);
    if (const std::string_view bad = config.invalid_field(); !bad.empty()) {
      return failure("devices.turntable." + std::string(bad), hal::Error::invalid_argument,
                     "out of the odrive-spin driver's range");
    }
    auto router = router_for(backing, board, spin->bus);
    if (!router) return std::unexpected(router.error());
    auto turntable = drivers::can::OdriveSpinTurntable::open(**router, *odometry, config);
    if (!turntable) {
      return failure("devices.turntable", turntable.error(),
                     "drive base on ODrive nodes " + std::to_string(odrive->left_node_id) + "/" +
                         std::to_string(odrive->right_node_id));
    }
    set->turntable_ = std::move(*turntable);
    std::string line = "turntable: odrive-spin drive base, nodes ";
    line += std::to_string(odrive->left_node_id);
    line += "/";
    line += std::to_string(odrive->right_node_id);
    line += " on bus ";
    line += spin->bus;
    line += " (";
    line += spin->can_interface;
    line += "), ";
    line += config.direction > 0 ? "ccw" : "cw";
    line += " at ";
    line += std::to_string(static_cast<int>(std::lround(config.spin_rate_deg_per_s)));
    line += " deg/s";
    set->descriptions_.insert(
        set->descriptions_.begin() + static_cast<std::ptrdiff_t>(turntable_line), std::move(line));
#else
    (void)spin;
    (void)turntable_line;
    return not_built("devices.turntable", "ODrive spin turntable");
#endif
  }
  return set;
}

std::expected<std::unique_ptr<hal::ConsoleLink>, DeviceError> open_console(
    const boards::BoardConfig& board, DeviceSet& devices, hal::Clock& clock) {
  const boards::ConsoleConfig& console = board.devices.console;
  if (std::holds_alternative<boards::StdioConsole>(console)) {
    auto link = drivers::FdConsoleLink::wrap(0, 1);
    if (!link) {
      return failure("devices.console", link.error(), "cannot use standard input and output");
    }
    return std::make_unique<drivers::FdConsoleLink>(std::move(*link));
  }
  if (const auto* serial = std::get_if<boards::SerialConsole>(&console)) {
    auto link =
        drivers::FdConsoleLink::open_tty(serial->device, static_cast<unsigned>(serial->baud));
    if (!link) {
      return failure("devices.console", link.error(),
                     "serial console " + serial->device + " at " + std::to_string(serial->baud) +
                         " bit/s: cannot open");
    }
    return std::make_unique<drivers::FdConsoleLink>(std::move(*link));
  }
  const auto& can_console = std::get<boards::CanConsole>(console);
#if MARVEL_HAVE_CAN_DRIVERS
  auto router = router_for(*devices.backing_, board, can_console.bus);
  if (!router) return std::unexpected(router.error());
  drivers::can::IsoTpParams params;
  params.tx_id = static_cast<std::uint32_t>(can_console.tx_id);
  params.rx_id = static_cast<std::uint32_t>(can_console.rx_id);
  auto link = drivers::can::CanConsoleLink::open(**router, clock, params);
  if (!link) {
    return failure("devices.console", link.error(),
                   "ISO-TP console on bus " + can_console.bus + " (" + can_console.can_interface +
                       "): cannot open");
  }
  return std::unique_ptr<hal::ConsoleLink>(std::move(*link));
#else
  (void)devices;
  (void)clock;
  (void)can_console;
  return not_built("devices.console", "CAN");
#endif
}

}  // namespace marvel::firmware
