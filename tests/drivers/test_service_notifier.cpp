// The service manager's notifications against a socket this test binds, as systemd would.
#include <catch2/catch.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "marvel/drivers/service_notifier.hpp"
#include "notify_socket.hpp"

using marvel::drivers::ServiceEnvironment;
using marvel::drivers::ServiceNotifier;
namespace fs = std::filesystem;

namespace {

using Manager = marvel::test::NotifySocket;

ServiceEnvironment env_for(const Manager& m, std::optional<std::string> usec = std::nullopt,
                           std::optional<std::string> pid = std::nullopt) {
  ServiceEnvironment env;
  env.notify_socket = m.name();
  env.watchdog_usec = std::move(usec);
  env.watchdog_pid = std::move(pid);
  env.pid = 4242;
  return env;
}

}  // namespace

TEST_CASE("service notifier: ready, status and stopping reach the manager's socket",
          "[drivers][service]") {
  for (const bool abstract : {false, true}) {
    INFO((abstract ? "abstract" : "path"));
    Manager manager("marvel-notify", abstract);
    auto n = ServiceNotifier::open(env_for(manager));
    REQUIRE(n.has_value());
    CHECK(n->enabled());
    CHECK(n->watchdog_period_ns() == 0);
    REQUIRE(n->ready("console on stdio; 4 places").has_value());
    REQUIRE(n->status("visit 913/visit-01 new place-1\nsecond line").has_value());
    REQUIRE(n->keep_alive(1'000).has_value());  // no watchdog: nothing sent
    REQUIRE(n->stopping().has_value());
    CHECK(manager.received() ==
          std::vector<std::string>{"READY=1\nSTATUS=console on stdio; 4 places",
                                   "STATUS=visit 913/visit-01 new place-1 second line",
                                   "STOPPING=1"});
    CHECK(n->counters().sent == 3);
    CHECK(n->counters().keepalives == 0);
  }
}

TEST_CASE("service notifier: the watchdog keep-alive goes out every half period",
          "[drivers][service]") {
  Manager manager("marvel-notify");
  auto n = ServiceNotifier::open(env_for(manager, "200000", "4242"));  // 200 ms, this pid
  REQUIRE(n.has_value());
  CHECK(n->watchdog_period_ns() == 200'000'000);
  const std::uint64_t t0 = 5'000'000'000;
  for (const std::uint64_t t : {t0, t0 + 50'000'000, t0 + 99'999'999, t0 + 100'000'000,
                                t0 + 150'000'000, t0 + 200'000'000}) {
    REQUIRE(n->keep_alive(t).has_value());
  }
  CHECK(manager.received() == std::vector<std::string>(3, "WATCHDOG=1"));  // t0, +100, +200 ms
  CHECK(n->counters().keepalives == 3);

  // A watchdog meant for another process (WATCHDOG_PID) is not ours.
  auto other = ServiceNotifier::open(env_for(manager, "200000", "1"));
  REQUIRE(other.has_value());
  CHECK(other->watchdog_period_ns() == 0);
  REQUIRE(other->keep_alive(t0).has_value());
  CHECK(manager.received().empty());
}

TEST_CASE("service notifier: without NOTIFY_SOCKET nothing is sent and nothing fails",
          "[drivers][service]") {
  ServiceEnvironment env;
  env.watchdog_usec = "200000";
  auto n = ServiceNotifier::open(env);
  REQUIRE(n.has_value());
  CHECK_FALSE(n->enabled());
  CHECK(n->watchdog_period_ns() == 0);
  CHECK(n->ready("x").has_value());
  CHECK(n->keep_alive(1).has_value());
  CHECK(n->counters().sent == 0);
  ServiceNotifier disabled;
  CHECK(disabled.stopping().has_value());
}

TEST_CASE(
    "service notifier: a malformed environment is named, a manager that went away is "
    "counted, never blocking",
    "[drivers][service]") {
  Manager manager("marvel-notify");
  auto bad_usec = ServiceNotifier::open(env_for(manager, "20s"));
  REQUIRE_FALSE(bad_usec.has_value());
  CHECK(bad_usec.error() ==
        "WATCHDOG_USEC: \"20s\" is not a watchdog period in microseconds (1..3600000000)");
  auto zero = ServiceNotifier::open(env_for(manager, "0"));
  CHECK_FALSE(zero.has_value());
  auto bad_pid = ServiceNotifier::open(env_for(manager, "1000", "me"));
  REQUIRE_FALSE(bad_pid.has_value());
  CHECK(bad_pid.error() == "WATCHDOG_PID: \"me\" is not a process id");
  ServiceEnvironment relative;
  relative.notify_socket = "run/notify";
  auto rel = ServiceNotifier::open(relative);
  REQUIRE_FALSE(rel.has_value());
  CHECK(rel.error().starts_with("NOTIFY_SOCKET: \"run/notify\" is neither"));
  ServiceEnvironment long_path;
  long_path.notify_socket = "/" + std::string(200, 'x');
  auto too_long = ServiceNotifier::open(long_path);
  REQUIRE_FALSE(too_long.has_value());
  CHECK(too_long.error().find("is longer than 107 bytes") != std::string::npos);

  ServiceEnvironment gone;
  gone.notify_socket = (fs::temp_directory_path() / "marvel-notify-nobody.sock").string();
  fs::remove(gone.notify_socket);
  auto n = ServiceNotifier::open(gone);
  REQUIRE(n.has_value());
  CHECK_FALSE(n->ready("up").has_value());
  CHECK(n->counters().failed == 1);

  // A manager that does not read: the socket fills, messages are dropped, the caller goes on.
  auto full = ServiceNotifier::open(env_for(manager));
  REQUIRE(full.has_value());
  int refused = 0;
  for (int i = 0; i < 5000 && refused == 0; ++i) {
    if (!full->status("a status line that fills the queue")) ++refused;
  }
  CHECK(refused == 1);
  CHECK(full->counters().failed == 1);
}
