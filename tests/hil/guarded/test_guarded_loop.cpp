// The firmware's acquisition loop under the allocation guard of marvel-guarded, on the host: the
// real drivers (V4L2 camera, MKS CAN turntable, ODrive odometry, GPIO step/dir turntable) over
// fake video nodes, simulated CAN nodes on the loopback bus and scripted GPIO lines.
#include <catch2/catch.hpp>

#include <array>
#include <memory>
#include <string>

#include "acquisition.hpp"
#include "alloc_guard.hpp"
#include "fake_v4l2.hpp"
#include "loop_guard.hpp"
#include "marvel/drivers/can/can_router.hpp"
#include "marvel/drivers/can/loopback_bus.hpp"
#include "marvel/drivers/can/mks_turntable.hpp"
#include "marvel/drivers/can/odrive_odometry.hpp"
#include "marvel/drivers/gpio/step_dir_turntable.hpp"
#include "marvel/drivers/v4l2/v4l2_stereo_camera.hpp"
#include "marvel/sim/devices/scripted_gpio.hpp"
#include "marvel/sim/devices/sim_device_clock.hpp"
#include "marvel/sim/devices/sim_mks_drive.hpp"
#include "marvel/sim/devices/sim_odrive_node.hpp"

using namespace marvel;
namespace can = marvel::drivers::can;
namespace v4l2 = marvel::drivers::v4l2;

namespace {

constexpr std::uint64_t kSecond = 1'000'000'000;
constexpr int kViews = 8;

/// Two fake capture nodes (YUYV 640x480, 30 frames/s) and the V4L2 camera over them, averaging
/// the centre 2x2 to the thesis rig's 288x227, all on `clock`.
struct Cameras {
  explicit Cameras(hal::Clock& clock) : system(clock) {
    for (const char* path : {"/dev/video0", "/dev/video1"}) {
      test::FakeNodeSpec spec;
      spec.path = path;
      spec.salt = path[10] == '0' ? 0 : 100;
      system.add(spec);
    }
    v4l2::V4l2CameraConfig config;
    config.left = v4l2::parse_selector("/dev/video0").value();
    config.right = v4l2::parse_selector("/dev/video1").value();
    config.pixel_format = v4l2::PixelFormat::yuyv;
    config.capture = {640, 480};
    config.processing = {288, 227};
    config.averaging = 2;
    auto opened = v4l2::V4l2StereoCamera::open(config, system, clock);
    INFO((opened ? std::string() : opened.error().message));
    REQUIRE(opened.has_value());
    camera = std::move(*opened);
  }
  test::FakeV4l2System system;
  std::unique_ptr<v4l2::V4l2StereoCamera> camera;
};

/// The CAN robot: MKS drive (node 80, 5:1 belt) and two ODrive axes on one loopback bus,
/// serviced by the clock the drivers wait on.
struct CanRobot {
  CanRobot()
      : host(*medium.endpoint()),
        drive_bus(*medium.endpoint()),
        left_bus(*medium.endpoint()),
        right_bus(*medium.endpoint()),
        router(host),
        drive(drive_bus, drive_config()),
        left_axis(left_bus, {0}),
        right_axis(right_bus, {1}) {
    clock.add(drive);
    clock.add(left_axis);
    clock.add(right_axis);
    left_axis.set_velocity(0.5);  // the base drives on while the table turns: poses change
    right_axis.set_velocity(-0.4);
    can::MksTurntableConfig table_config;
    table_config.node_id = 80;
    table_config.gear_ratio = 5.0;
    table_config.speed_rpm = 300;
    table_config.home_timeout_s = 30.0;
    table_config.move_timeout_s = 10.0;
    turntable = can::MksTurntable::open(router, table_config).value();
    can::OdriveOdometryConfig odometry_config;
    odometry_config.left_node = 0;
    odometry_config.right_node = 1;
    odometry_config.right_sign = -1;
    odometry = can::OdriveOdometry::open(router, clock, odometry_config).value();
  }
  static sim::devices::SimMksDriveConfig drive_config() {
    sim::devices::SimMksDriveConfig c;
    c.node_id = 80;
    c.home_speed_rpm = 300;
    return c;
  }
  sim::devices::SimDeviceClock clock{1'000'000, 5 * kSecond};
  can::LoopbackBus medium;
  can::LoopbackEndpoint& host;
  can::LoopbackEndpoint& drive_bus;
  can::LoopbackEndpoint& left_bus;
  can::LoopbackEndpoint& right_bus;
  can::CanRouter router;
  sim::devices::SimMksDrive drive;
  sim::devices::SimOdriveNode left_axis;
  sim::devices::SimOdriveNode right_axis;
  std::unique_ptr<can::MksTurntable> turntable;
  std::unique_ptr<can::OdriveOdometry> odometry;
  Cameras cameras{clock};
};

/// The GPIO robot: a step/dir turntable (3200 steps x 5:1) on scripted lines with a home
/// switch at 0 deg, starting at 123 deg.
struct GpioRobot {
  static drivers::gpio::StepDirTurntableConfig table_config() {
    drivers::gpio::StepDirTurntableConfig c;
    c.step_line = "TT_STEP";
    c.dir_line = "TT_DIR";
    c.home_line = "TT_HOME";
    c.enable_line = "TT_EN";
    c.steps_per_rev = 3200;
    c.gear_ratio = 5.0;
    c.max_step_rate_hz = 20'000.0;
    c.ramp_steps_per_s2 = 100'000.0;
    c.homing_step_rate_hz = 10'000.0;
    return c;
  }
  static sim::devices::ScriptedStepDirRigConfig rig_config() {
    sim::devices::ScriptedStepDirRigConfig c;
    c.steps_per_table_rev = 16'000;
    c.start_angle_deg = 123.0;
    return c;
  }
  sim::devices::SimDeviceClock clock{1'000'000, 5 * kSecond};
  sim::devices::ScriptedStepDirRig rig{clock, rig_config()};
  drivers::gpio::StepDirTurntable turntable{
      drivers::gpio::StepDirLines{rig.step(), rig.dir(), rig.home(), &rig.enable()}, clock,
      table_config()};
  Cameras cameras{clock};
};

firmware::AcquisitionSettings settings() {
  firmware::AcquisitionSettings s;
  s.views = kViews;
  s.step_angle_deg = 45.0;
  s.home_timeout_ns = 60 * kSecond;
  s.move_timeout_ns = 20 * kSecond;
  s.capture_timeout_ns = 2 * kSecond;
  return s;
}

}  // namespace

TEST_CASE("guarded loop: V4L2 camera, MKS turntable and ODrive odometry allocate nothing",
          "[guarded]") {
  CanRobot robot;
  firmware::Acquisition acquisition(settings(), robot.cameras.camera->image_size());
  hal::Clock& clock = robot.clock;
  const firmware::AcquisitionDevices devices{*robot.cameras.camera, *robot.turntable,
                                             robot.odometry.get(), clock};
  hil::LoopAllocationGuard guard;
  guard.install();
  const bool complete = acquisition.run(devices);
  guard.uninstall();
  INFO(guard.summary());
  INFO((acquisition.failure() ? acquisition.failure()->describe() : std::string()));
  REQUIRE(complete);
  REQUIRE(guard.loops() == 1);
  CHECK(guard.views() == kViews);
  CHECK(guard.allocations() == 0);
  CHECK(guard.clean());
  CHECK(guard.summary() == "allocation guard: 0 allocations in the acquisition loop (8 views)");
  REQUIRE(acquisition.views().size() == kViews);
  double last_x = -1.0;
  for (const firmware::AcquiredView& view : acquisition.views()) {
    INFO("view " << view.index);
    CHECK(view.reported_deg == Approx(45.0 * view.index).margin(0.05));
    REQUIRE(view.odometry.has_value());
    REQUIRE(view.odometry->has_value());
    CHECK((*view.odometry)->pose.x_m != last_x);  // the base moved between views
    last_x = (*view.odometry)->pose.x_m;
  }
  CHECK(acquisition.camera_counters().pairs == kViews);
  CHECK(acquisition.odometry_failures() == 0);
}

TEST_CASE("guarded loop: V4L2 camera and GPIO step/dir turntable allocate nothing", "[guarded]") {
  GpioRobot robot;
  firmware::Acquisition acquisition(settings(), robot.cameras.camera->image_size());
  const firmware::AcquisitionDevices devices{*robot.cameras.camera, robot.turntable, nullptr,
                                             robot.clock};
  hil::LoopAllocationGuard guard;
  guard.install();
  const bool complete = acquisition.run(devices);
  guard.uninstall();
  INFO(guard.summary());
  INFO((acquisition.failure() ? acquisition.failure()->describe() : std::string()));
  REQUIRE(complete);
  CHECK(guard.summary() == "allocation guard: 0 allocations in the acquisition loop (8 views)");
  REQUIRE(acquisition.views().size() == kViews);
  CHECK(robot.rig.angle_deg() == Approx(315.0).margin(0.05));
  for (const firmware::AcquiredView& view : acquisition.views()) {
    CHECK_FALSE(view.odometry.has_value());
  }
}

TEST_CASE("guarded loop: an allocation inside the loop is caught with its stack", "[guarded]") {
  CanRobot robot;
  firmware::Acquisition acquisition(settings(), robot.cameras.camera->image_size());
  const firmware::AcquisitionDevices devices{*robot.cameras.camera, *robot.turntable,
                                             robot.odometry.get(), robot.clock};
  int calls = 0;
  const auto allocating = [&calls](const firmware::AcquiredView&) {
    // What the loop must not do: text built per view.
    auto* text = new std::string(64, 'x');
    test::keep_alive(text);
    delete text;
    return ++calls < 3;  // then stop: the loop's end is still probed
  };
  hil::LoopAllocationGuard guard;
  guard.install();
  const bool complete = acquisition.run(devices, allocating);
  guard.uninstall();
  INFO(guard.summary());
  CHECK_FALSE(complete);
  REQUIRE(acquisition.failure().has_value());
  CHECK(acquisition.failure()->stage == firmware::AcquisitionStage::view_callback);
  CHECK(guard.loops() == 1);
  CHECK(guard.views() == 3);
  CHECK(guard.allocations() >= 3);
  CHECK_FALSE(guard.clean());
  CHECK(guard.summary().starts_with("allocation guard: "));
  CHECK(guard.summary().find(" allocations in the acquisition loop (3 views):\n") !=
        std::string::npos);
}

TEST_CASE("guarded loop: a loop that never starts is reported, not passed", "[guarded]") {
  CanRobot robot;
  robot.drive.set_never_homes(true);
  firmware::AcquisitionSettings s = settings();
  s.home_timeout_ns = 2 * kSecond;
  firmware::Acquisition acquisition(s, robot.cameras.camera->image_size());
  const firmware::AcquisitionDevices devices{*robot.cameras.camera, *robot.turntable,
                                             robot.odometry.get(), robot.clock};
  hil::LoopAllocationGuard guard;
  guard.install();
  CHECK_FALSE(acquisition.run(devices));
  guard.uninstall();
  REQUIRE(acquisition.failure().has_value());
  CHECK(acquisition.failure()->describe() == "home: timeout");
  CHECK(guard.loops() == 0);
  CHECK_FALSE(guard.clean());
  CHECK(guard.summary() == "allocation guard: the acquisition loop did not run");
}

TEST_CASE("guarded loop: a progress check stops the acquisition mid-move, allocating nothing",
          "[guarded]") {
  CanRobot robot;
  firmware::Acquisition acquisition(settings(), robot.cameras.camera->image_size());
  // Counted per phase in fixed storage: the check runs inside the loop.
  std::array<int, 6> asked{};
  int view3_polls = 0;
  const auto check = [&](const firmware::VisitProgress& at) {
    ++asked[static_cast<std::size_t>(at.phase)];
    if (at.views != kViews) return false;
    // The operator's abort arrives 20 polls (20 ms) into the move to view 3 (90 -> 135 deg).
    return !(at.phase == firmware::VisitPhase::move && at.view == 3 && ++view3_polls == 20);
  };
  const firmware::AcquisitionDevices devices{
      *robot.cameras.camera, *robot.turntable, robot.odometry.get(), robot.clock, nullptr, check};
  hil::LoopAllocationGuard guard;
  guard.install();
  const bool complete = acquisition.run(devices);
  guard.uninstall();
  INFO(guard.summary());
  CHECK_FALSE(complete);
  REQUIRE(acquisition.failure().has_value());
  const firmware::AcquisitionFailure& f = *acquisition.failure();
  CHECK(f.stage == firmware::AcquisitionStage::move);
  CHECK(f.view == 3);
  CHECK(f.error == hal::Error::cancelled);
  CHECK(f.where() == "view 3 (135 deg): move");
  CHECK(f.describe() == "view 3 (135 deg): move: cancelled");
  CHECK(guard.allocations() == 0);
  CHECK(guard.views() == 3);
  CHECK(acquisition.views().size() == 3);
  // Asked while homing, at every poll of the moves, before each capture and each processing.
  CHECK(asked[static_cast<std::size_t>(firmware::VisitPhase::home)] > 1);
  CHECK(asked[static_cast<std::size_t>(firmware::VisitPhase::capture)] == 3);
  CHECK(asked[static_cast<std::size_t>(firmware::VisitPhase::processing)] == 3);
  CHECK(asked[static_cast<std::size_t>(firmware::VisitPhase::move)] > 20);
  CHECK(view3_polls == 20);
  // The table was stopped short of the view (the drive reports where at the next reads) and
  // stays there.
  CHECK(robot.turntable->status().state == hal::TurntableState::idle);
  const auto settle = [&](std::uint64_t ns) {
    for (std::uint64_t t = 0; t < ns; t += 1'000'000) {
      robot.clock.sleep_until_ns(robot.clock.now_ns() + 1'000'000);
      REQUIRE(robot.turntable->service(robot.clock.now_ns()).has_value());
    }
    return robot.turntable->status().position_deg;
  };
  const double stopped_deg = settle(200'000'000);
  CHECK(stopped_deg > 90.5);
  CHECK(stopped_deg < 134.5);
  CHECK(settle(kSecond) == Approx(stopped_deg).margin(0.01));
  CHECK(robot.turntable->status().state == hal::TurntableState::idle);
  // The camera was stopped as after any failure: a new run starts it again and completes.
  const firmware::AcquisitionDevices plain{*robot.cameras.camera, *robot.turntable,
                                           robot.odometry.get(), robot.clock};
  CHECK(acquisition.run(plain));
}

namespace {

/// The CAN robot's turntable, except that the move to `fault_deg` faults with a detail, as the
/// drive-base turntable reports an axis error.
class FaultingTurntable final : public hal::Turntable {
 public:
  FaultingTurntable(hal::Turntable& table, double fault_deg) : table_(table), at_(fault_deg) {}
  hal::Result<void> home() override { return table_.home(); }
  hal::Result<void> move_to(double angle_deg) override {
    if (angle_deg == at_) faulted_ = true;
    return table_.move_to(angle_deg);
  }
  hal::Result<void> stop() override { return table_.stop(); }
  hal::Result<void> service(std::uint64_t now_ns) override {
    if (faulted_) return std::unexpected(hal::Error::fault);
    return table_.service(now_ns);
  }
  [[nodiscard]] hal::TurntableStatus status() const noexcept override {
    hal::TurntableStatus s = table_.status();
    if (faulted_) {
      s.state = hal::TurntableState::fault;
      s.last_fault = hal::Error::fault;
    }
    return s;
  }
  [[nodiscard]] std::string_view fault_detail() const noexcept override {
    return faulted_ ? "left wheel (node 3): axis_error 0x00000040" : "";
  }

 private:
  hal::Turntable& table_;
  double at_;
  bool faulted_ = false;
};

}  // namespace

TEST_CASE("guarded loop: a turntable fault's detail is kept in the failure, allocating nothing",
          "[guarded]") {
  CanRobot robot;
  FaultingTurntable table(*robot.turntable, 90.0);
  firmware::Acquisition acquisition(settings(), robot.cameras.camera->image_size());
  const firmware::AcquisitionDevices devices{*robot.cameras.camera, table, robot.odometry.get(),
                                             robot.clock};
  hil::LoopAllocationGuard guard;
  guard.install();
  CHECK_FALSE(acquisition.run(devices));
  guard.uninstall();
  CHECK(guard.allocations() == 0);
  REQUIRE(acquisition.failure().has_value());
  CHECK(acquisition.failure()->describe() ==
        "view 2 (90 deg): move: fault (left wheel (node 3): axis_error 0x00000040)");
  // A failure that is not the turntable's fault carries no detail.
  CanRobot second;
  second.drive.set_never_homes(true);
  firmware::AcquisitionSettings s = settings();
  s.home_timeout_ns = kSecond;
  firmware::Acquisition other(s, second.cameras.camera->image_size());
  const firmware::AcquisitionDevices plain{*second.cameras.camera, *second.turntable,
                                           second.odometry.get(), second.clock};
  CHECK_FALSE(other.run(plain));
  REQUIRE(other.failure().has_value());
  CHECK(other.failure()->describe() == "home: timeout");
}

TEST_CASE(
    "guarded loop: a progress check stops the acquisition before a capture or a view's "
    "processing",
    "[guarded]") {
  for (const firmware::VisitPhase phase :
       {firmware::VisitPhase::capture, firmware::VisitPhase::processing}) {
    INFO("stopped before " << firmware::to_string(phase) << " of view 2");
    CanRobot robot;
    firmware::Acquisition acquisition(settings(), robot.cameras.camera->image_size());
    int processed = 0;
    const auto on_view = [&](const firmware::AcquiredView&) { return ++processed > 0; };
    const auto check = [&](const firmware::VisitProgress& at) {
      return !(at.phase == phase && at.view == 2);
    };
    const firmware::AcquisitionDevices devices{
        *robot.cameras.camera, *robot.turntable, robot.odometry.get(), robot.clock, nullptr, check};
    hil::LoopAllocationGuard guard;
    guard.install();
    CHECK_FALSE(acquisition.run(devices, on_view));
    guard.uninstall();
    CHECK(guard.allocations() == 0);
    REQUIRE(acquisition.failure().has_value());
    const firmware::AcquisitionFailure& f = *acquisition.failure();
    CHECK(f.error == hal::Error::cancelled);
    CHECK(f.view == 2);
    // Before the capture: two views acquired; before the processing: three, two processed.
    const bool at_capture = phase == firmware::VisitPhase::capture;
    CHECK(f.stage == (at_capture ? firmware::AcquisitionStage::capture
                                 : firmware::AcquisitionStage::view_callback));
    CHECK(f.where() ==
          (at_capture ? "view 2 (90 deg): capture" : "view 2 (90 deg): view processing"));
    CHECK(acquisition.views().size() == (at_capture ? 2U : 3U));
    CHECK(processed == 2);
    // Between moves the table stands on the view: nothing had to stop it.
    CHECK(robot.turntable->status().state == hal::TurntableState::idle);
    CHECK(robot.turntable->status().position_deg == Approx(90.0).margin(0.05));
  }
}
