// Tests of the replay HAL: conformance suites, view selection, timing and fault injection.
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <memory>
#include <vector>

#include "conformance/odometry_conformance.hpp"
#include "conformance/stereo_camera_conformance.hpp"
#include "conformance/turntable_conformance.hpp"
#include "marvel/hal/turntable_wait.hpp"
#include "marvel/sim/sequence/replay.hpp"
#include "marvel/sim/sequence/sequence_reader.hpp"
#include "marvel/sim/sim_clock.hpp"
#include "synthetic_sequence.hpp"

using namespace marvel;

namespace {

constexpr std::uint64_t kSecond = 1'000'000'000;

/// The synthetic 8-view sequence written once per test case into a temp dir.
struct Fixture {
  test::TempDir dir{"replay"};
  test::SyntheticSequence synthetic = test::make_synthetic();
  sim::Sequence sequence = test::write_synthetic(synthetic, dir.path());

  std::shared_ptr<sim::ReplaySession> open(sim::SimClock& clock, sim::ReplayConfig config = {}) {
    auto session = sim::ReplaySession::open(sequence, clock, config);
    REQUIRE(session.has_value());
    return *session;
  }
};

struct Buffers {
  explicit Buffers(core::ImageSize image) : size(image), l(image.pixels()), r(image.pixels()) {}
  core::ImageU8 left() { return {l.data(), size.width, size.height, size.width}; }
  core::ImageU8 right() { return {r.data(), size.width, size.height, size.width}; }
  core::ImageSize size;
  std::vector<std::uint8_t> l, r;
};

bool same_pixels(const std::vector<std::uint8_t>& got, const imageio::Image8& want) {
  return std::equal(got.begin(), got.end(), want.pixels().begin(), want.pixels().end());
}

double angle_error(double a, double b) {
  double d = std::fmod(std::fabs(a - b), 360.0);
  return d > 180.0 ? 360.0 - d : d;
}

struct TurntableRig {
  std::unique_ptr<sim::SimClock> owned_clock = std::make_unique<sim::SimClock>(5 * kSecond);
  sim::SimClock* clock = owned_clock.get();
  std::unique_ptr<sim::ReplayTurntable> turntable;
};

struct OdometryRig {
  std::unique_ptr<sim::SimClock> clock = std::make_unique<sim::SimClock>(kSecond);
  std::unique_ptr<sim::ReplayTurntable> turntable;
  std::unique_ptr<sim::ReplayOdometry> odometry;
  int view = 0;
  void step() {
    view = (view + 1) % 8;
    REQUIRE(turntable->move_to(45.0 * view).has_value());
    REQUIRE(hal::wait_until_idle(*turntable, *clock, 10 * kSecond).has_value());
  }
};

}  // namespace

TEST_CASE("replay: ReplayStereoCamera conforms to hal::StereoCamera", "[unit]") {
  Fixture f;
  sim::SimClock clock(3 * kSecond);
  conformance::stereo_camera_suite(
      [&] { return std::make_unique<sim::ReplayStereoCamera>(f.open(clock)); }, 5);
}

TEST_CASE("replay: ReplayTurntable conforms to hal::Turntable", "[unit]") {
  Fixture f;
  const double accuracy = test::max_reported_error_deg(f.synthetic) + 1e-9;
  REQUIRE(accuracy > 0.1);  // the replay reports the recorded (noisy) angle
  conformance::turntable_suite(
      [&] {
        TurntableRig rig;
        rig.turntable = std::make_unique<sim::ReplayTurntable>(
            f.open(*rig.clock, {.speed_deg_per_s = 90.0, .start_position_deg = 200.0}));
        return rig;
      },
      accuracy, 10 * kSecond);
}

TEST_CASE("replay: ReplayOdometry conforms to hal::Odometry", "[unit]") {
  Fixture f;
  conformance::odometry_suite([&] {
    OdometryRig rig;
    auto session = f.open(*rig.clock, {.speed_deg_per_s = 120.0});
    rig.turntable = std::make_unique<sim::ReplayTurntable>(session);
    rig.odometry = std::make_unique<sim::ReplayOdometry>(session);
    REQUIRE(rig.turntable->home().has_value());
    REQUIRE(hal::wait_until_idle(*rig.turntable, *rig.clock, 10 * kSecond).has_value());
    return rig;
  });
}

TEST_CASE("replay: moving to view k's angle delivers exactly view k's pixels", "[unit]") {
  Fixture f;
  sim::SimClock clock(7 * kSecond);
  auto session = f.open(clock, {.speed_deg_per_s = 60.0});
  sim::ReplayTurntable turntable(session);
  sim::ReplayStereoCamera camera(session);
  sim::ReplayOdometry odometry(session);
  Buffers b(camera.image_size());
  REQUIRE(camera.image_size() == core::ImageSize{64, 48});
  REQUIRE(camera.start().has_value());
  REQUIRE(turntable.home().has_value());
  REQUIRE(hal::wait_until_idle(turntable, clock, 20 * kSecond).has_value());

  std::uint64_t last_ts = 0;
  std::uint32_t last_seq = 0;
  bool first = true;
  for (const int k : {3, 0, 7, 1, 6, 2, 5, 4, 4}) {
    INFO("view " << k);
    // A target within the tolerance of the commanded angle selects the view; the position then
    // reads the recorded reported angle.
    REQUIRE(turntable.move_to(45.0 * k + 1.5 + 360.0).has_value());
    REQUIRE(hal::wait_until_idle(turntable, clock, 20 * kSecond).has_value());
    const auto& recorded = f.synthetic.views[static_cast<std::size_t>(k)];
    REQUIRE(turntable.status().position_deg ==
            Approx(std::fmod(recorded.reported_angle_deg + 360.0, 360.0)).margin(1e-9));
    REQUIRE(session->current_view() == k);

    const auto got = camera.capture(b.left(), b.right(), kSecond);
    REQUIRE(got.has_value());
    REQUIRE(camera.last_delivered_view() == k);
    REQUIRE(same_pixels(b.l, f.synthetic.left[static_cast<std::size_t>(k)]));
    REQUIRE(same_pixels(b.r, f.synthetic.right[static_cast<std::size_t>(k)]));
    // Timestamps are session-clock times keeping the recorded left/right offset.
    REQUIRE(got->left_timestamp_ns <= clock.now_ns());
    REQUIRE(static_cast<std::int64_t>(got->right_timestamp_ns - got->left_timestamp_ns) ==
            static_cast<std::int64_t>(recorded.right_timestamp_ns - recorded.left_timestamp_ns));
    if (!first) {
      REQUIRE(got->left_timestamp_ns > last_ts);
      REQUIRE(got->sequence == last_seq + 1);
    }
    REQUIRE(got->dropped_before == 0);
    first = false;
    last_ts = got->left_timestamp_ns;
    last_seq = got->sequence;

    // The odometry reads the recorded, noisy values of the view.
    const auto odo = odometry.read();
    REQUIRE(odo.has_value());
    REQUIRE(odo->pose.x_m == Approx(recorded.odometry->pose.x_m).margin(1e-12));
    REQUIRE(odo->pose.y_m == Approx(recorded.odometry->pose.y_m).margin(1e-12));
    REQUIRE(odo->pose.theta_rad == Approx(recorded.odometry->pose.theta_rad).margin(1e-12));
  }
  REQUIRE(camera.counters().pairs == 9);
  REQUIRE(camera.counters().dropped_frames == 0);
}

TEST_CASE("replay: unrecorded angles and captures between views are not_found", "[unit]") {
  Fixture f;
  sim::SimClock clock;
  auto session = f.open(clock);
  sim::ReplayTurntable turntable(session);
  sim::ReplayStereoCamera camera(session);
  Buffers b(camera.image_size());
  REQUIRE(camera.start().has_value());
  REQUIRE(turntable.home().has_value());
  REQUIRE(hal::wait_until_idle(turntable, clock, 20 * kSecond).has_value());
  REQUIRE(turntable.move_to(22.5).error() == hal::Error::not_found);
  REQUIRE(turntable.counters().unrecorded_targets == 1);
  REQUIRE(turntable.status().state == hal::TurntableState::idle);
  REQUIRE(turntable.move_to(180.0).has_value());
  clock.advance_ns(kSecond);
  REQUIRE(turntable.service(clock.now_ns()).has_value());
  REQUIRE(turntable.status().state == hal::TurntableState::moving);
  const std::uint64_t before = clock.now_ns();
  REQUIRE(camera.capture(b.left(), b.right(), kSecond).error() == hal::Error::not_found);
  REQUIRE(clock.now_ns() == before);  // returned at once
  REQUIRE(turntable.stop().has_value());
  REQUIRE(camera.capture(b.left(), b.right(), kSecond).error() == hal::Error::not_found);
  REQUIRE(session->current_view() == std::nullopt);
}

TEST_CASE("replay: fault injection surfaces as the HAL's typed errors", "[unit]") {
  Fixture f;
  sim::SimClock clock(kSecond);

  SECTION("a dropped frame is counted and reported in dropped_before") {
    auto session = f.open(clock);
    sim::ReplayStereoCamera camera(session);
    Buffers b(camera.image_size());
    REQUIRE(camera.start().has_value());
    const auto a = camera.capture(b.left(), b.right(), kSecond);
    REQUIRE(a.has_value());
    session->drop_next_frames();
    const auto c = camera.capture(b.left(), b.right(), kSecond);
    REQUIRE(c.has_value());
    REQUIRE(c->dropped_before == 1);
    REQUIRE(c->sequence == a->sequence + 1);
    REQUIRE(c->left_timestamp_ns - a->left_timestamp_ns == 2 * session->config().frame_period_ns);
    REQUIRE(camera.counters().dropped_frames == 1);
    const auto d = camera.capture(b.left(), b.right(), kSecond);
    REQUIRE(d->dropped_before == 0);
  }
  SECTION("in sequential playback a dropped frame skips a view") {
    auto session = f.open(clock, {.capture_mode = sim::ReplayCaptureMode::sequential});
    sim::ReplayStereoCamera camera(session);
    Buffers b(camera.image_size());
    REQUIRE(camera.start().has_value());
    REQUIRE(camera.capture(b.left(), b.right(), kSecond).has_value());
    REQUIRE(camera.last_delivered_view() == 0);
    REQUIRE(same_pixels(b.l, f.synthetic.left[0]));
    session->drop_next_frames();
    const auto got = camera.capture(b.left(), b.right(), kSecond);
    REQUIRE(got.has_value());
    REQUIRE(got->dropped_before == 1);
    REQUIRE(camera.last_delivered_view() == 2);
    REQUIRE(same_pixels(b.l, f.synthetic.left[2]));
    REQUIRE(same_pixels(b.r, f.synthetic.right[2]));
    REQUIRE(camera.counters().dropped_frames == 1);
    REQUIRE(session->last_view() == 2);
  }
  SECTION("a camera timeout returns timeout after the timeout elapsed on the clock") {
    auto session = f.open(clock);
    sim::ReplayStereoCamera camera(session);
    Buffers b(camera.image_size());
    REQUIRE(camera.start().has_value());
    session->time_out_next_capture();
    const std::uint64_t start = clock.now_ns();
    REQUIRE(camera.capture(b.left(), b.right(), 250'000'000).error() == hal::Error::timeout);
    REQUIRE(clock.now_ns() - start == 250'000'000);
    REQUIRE(camera.counters().timeouts == 1);
    REQUIRE(camera.capture(b.left(), b.right(), kSecond).has_value());
    // A timeout shorter than the frame period also times out.
    const std::uint64_t t0 = clock.now_ns();
    REQUIRE(camera.capture(b.left(), b.right(), 1'000).error() == hal::Error::timeout);
    REQUIRE(clock.now_ns() - t0 == 1'000);
    REQUIRE(camera.counters().timeouts == 2);
  }
  SECTION("a turntable that fails to home faults with timeout after its home timeout") {
    auto session = f.open(clock, {.home_timeout_ns = 4 * kSecond});
    sim::ReplayTurntable turntable(session);
    session->fail_homing();
    const std::uint64_t start = clock.now_ns();
    REQUIRE(turntable.home().has_value());
    const auto result = hal::wait_until_idle(turntable, clock, 60 * kSecond);
    REQUIRE(result.error() == hal::Error::timeout);
    REQUIRE(turntable.status().state == hal::TurntableState::fault);
    REQUIRE(turntable.status().last_fault == hal::Error::timeout);
    REQUIRE(clock.now_ns() - start >= 4 * kSecond);
    REQUIRE(clock.now_ns() - start <= 4 * kSecond + 2'000'000);
    REQUIRE(turntable.move_to(90.0).error() == hal::Error::not_ready);
    REQUIRE(turntable.counters().faults == 1);
    // home() clears the fault once the switch works again.
    session->fail_homing(false);
    REQUIRE(turntable.home().has_value());
    REQUIRE(hal::wait_until_idle(turntable, clock, 60 * kSecond).has_value());
    REQUIRE(turntable.status().state == hal::TurntableState::idle);
  }
  SECTION("missing and corrupt image files give not_found and corrupt_data") {
    auto session = f.open(clock);
    sim::ReplayStereoCamera camera(session);
    Buffers b(camera.image_size());
    REQUIRE(camera.start().has_value());
    session->lose_next_image();
    REQUIRE(camera.capture(b.left(), b.right(), kSecond).error() == hal::Error::not_found);
    session->corrupt_next_image();
    REQUIRE(camera.capture(b.left(), b.right(), kSecond).error() == hal::Error::corrupt_data);
    REQUIRE(camera.counters().error_frames == 1);
    REQUIRE(camera.counters().dropped_frames == 2);
    const auto ok = camera.capture(b.left(), b.right(), kSecond);
    REQUIRE(ok.has_value());
    REQUIRE(ok->dropped_before == 2);
    REQUIRE(same_pixels(b.l, f.synthetic.left[0]));

    // The same from real files: a truncated image, one of the wrong size, a deleted one.
    const auto& v0 = f.sequence.views[0];
    const auto right_path = f.sequence.file(v0.right_image);
    std::filesystem::resize_file(right_path, 40);
    REQUIRE(camera.capture(b.left(), b.right(), kSecond).error() == hal::Error::corrupt_data);
    {
      std::ofstream garbage(right_path, std::ios::binary | std::ios::trunc);
      garbage << "P5\n8 8\n255\n" << std::string(64, 'x');
    }
    REQUIRE(camera.capture(b.left(), b.right(), kSecond).error() == hal::Error::corrupt_data);
    std::filesystem::remove(f.sequence.file(v0.left_image));
    REQUIRE(camera.capture(b.left(), b.right(), kSecond).error() == hal::Error::not_found);
    REQUIRE(camera.counters().error_frames == 3);
    REQUIRE(camera.counters().pairs == 1);
  }
}

TEST_CASE("replay: a sequence without odometry gives not_supported and bad configs are refused",
          "[unit]") {
  test::TempDir dir("no-odo");
  const auto s = test::make_synthetic({.views = 4, .step_deg = 90.0, .odometry = false});
  const sim::Sequence seq = test::write_synthetic(s, dir.path());
  sim::SimClock clock;
  auto session = sim::ReplaySession::open(seq, clock);
  REQUIRE(session.has_value());
  sim::ReplayOdometry odometry(*session);
  REQUIRE(odometry.read().error() == hal::Error::not_supported);
  REQUIRE(odometry.reset().error() == hal::Error::not_supported);
  REQUIRE(sim::ReplaySession::open(seq, clock, {.speed_deg_per_s = 0.0}).error().code ==
          sim::SequenceErrorCode::invalid_argument);
  REQUIRE(sim::ReplaySession::open(seq, clock, {.view_tolerance_deg = 200.0}).error().code ==
          sim::SequenceErrorCode::invalid_argument);
  REQUIRE(sim::ReplaySession::open(sim::Sequence{}, clock).error().code ==
          sim::SequenceErrorCode::invalid_argument);
}

TEST_CASE("replay: a robot-turning sequence of 18 views at 20 deg replays its odometry error",
          "[unit]") {
  test::TempDir dir("robot");
  const auto s = test::make_synthetic({.views = 18,
                                       .step_deg = 20.0,
                                       .width = 16,
                                       .height = 12,
                                       .mode = sim::AcquisitionMode::robot_turning,
                                       .ground_truth = false});
  const sim::Sequence seq = test::write_synthetic(s, dir.path());
  sim::SimClock clock;
  auto session = sim::ReplaySession::open(seq, clock, {.speed_deg_per_s = 30.0});
  REQUIRE(session.has_value());
  sim::ReplayTurntable robot(*session);
  sim::ReplayStereoCamera camera(*session);
  Buffers b(camera.image_size());
  REQUIRE(camera.start().has_value());
  REQUIRE(robot.home().has_value());
  REQUIRE(hal::wait_until_idle(robot, clock, 30 * kSecond).has_value());
  for (int k = 0; k < 18; ++k) {
    REQUIRE(robot.move_to(20.0 * k).has_value());
    REQUIRE(hal::wait_until_idle(robot, clock, 30 * kSecond).has_value());
    REQUIRE(angle_error(robot.status().position_deg,
                        s.views[static_cast<std::size_t>(k)].reported_angle_deg) < 1e-9);
    REQUIRE(camera.capture(b.left(), b.right(), kSecond).has_value());
    REQUIRE(same_pixels(b.l, s.left[static_cast<std::size_t>(k)]));
  }
}
