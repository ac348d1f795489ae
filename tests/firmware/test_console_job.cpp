// `marvel --console` as an operator drives it: commands on standard input over the recorded tour
// (host-sim, stdio console), the replies and telemetry on standard output, the database kept
// between sessions; and a console device that cannot open.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>

#include "notify_socket.hpp"
#include "recorded_tour.hpp"
#include "run_program.hpp"

namespace fs = std::filesystem;

namespace {

std::size_t count_of(std::string_view text, std::string_view part) {
  std::size_t n = 0;
  for (std::size_t at = text.find(part); at != std::string_view::npos;
       at = text.find(part, at + part.size())) {
    ++n;
  }
  return n;
}

bool contains(std::string_view text, std::string_view part) {
  return text.find(part) != std::string_view::npos;
}

/// The reply lines of the command typed as `command`: from its first data or status line to
/// its status line (ok / err), inclusive. The commands of a session are answered in order.
std::string reply_to(const std::string& output, std::size_t index) {
  // Every command's reply ends with exactly one status line.
  std::size_t start = output.find("help lists the commands");
  REQUIRE(start != std::string::npos);
  start = output.find('\n', start) + 1;
  // Skip the banner's lines (models:, tour:).
  while (output.compare(start, 7, "models:") == 0 || output.compare(start, 5, "tour:") == 0) {
    start = output.find('\n', start) + 1;
  }
  for (std::size_t i = 0;; ++i) {
    std::size_t end = start;
    for (;;) {
      const std::size_t eol = output.find('\n', end);
      REQUIRE(eol != std::string::npos);
      const std::string_view l(output.data() + end, eol - end);
      end = eol + 1;
      if (l.starts_with("ok") || l.starts_with("err ")) break;
    }
    if (i == index) return output.substr(start, end - start);
    start = end;
  }
}

struct Session {
  fs::path root;
  std::string board;
  fs::path tour;

  Session() {
    tour = marvel::test::recorded_tour_or_skip();
    root = fs::temp_directory_path() / "marvel-console-job-test";
    fs::remove_all(root);
    fs::create_directories(root / "boards" / "host-sim");
    fs::copy_file(fs::path(MARVEL_SOURCE_DIR) / "boards" / "host-sim" / "board.toml",
                  root / "boards" / "host-sim" / "board.toml");
    board = (root / "boards" / "host-sim").string();
  }

  /// Runs `marvel --console` with `commands` on standard input; `env` (NAME=value) are set
  /// for it.
  marvel::test::RunResult type(const std::string& commands, bool fresh,
                               const std::vector<std::string>& env = {}) {
    const fs::path input = root / "commands.txt";
    std::ofstream(input) << commands;
    std::vector<std::string> args = env;
    args.insert(args.end(), {MARVEL_EXE, "--board", board, "--tour", tour.string(), "--console"});
    if (fresh) args.push_back("--fresh");
    return marvel::test::run_program("/usr/bin/env", args, input.string());
  }
};

}  // namespace

TEST_CASE("marvel --console runs visits on command and answers every line", "[firmware][console]") {
  Session s;
  const auto first = s.type(
      "version\r\nrun 3\r\nplaces\r\nmap\r\nvisits\r\nrun lots\r\nwarp 9\r\n"
      "telemetry on 1\r\nrun\r\nstatus\r\nlost\r\nperf\r\nquit\r\nrun 5\r\n",
      true);
  INFO(first.output);
  REQUIRE(first.exit_code == 0);
  CHECK(contains(first.output, "marvel 0.1.0 console, board host-sim; help lists the commands"));
  CHECK(contains(first.output, "models: starting from an empty database (--fresh)"));
  CHECK(contains(first.output, "tour: 37 visits from "));
  CHECK(reply_to(first.output, 0).starts_with("ok marvel 0.1.0, board host-sim, profile "));
  // run 3: three visits in tour order, each with its times, then the summary.
  const std::string run3 = reply_to(first.output, 1);
  CHECK(count_of(run3, "\n  visit ") + (run3.starts_with("  visit ") ? 1 : 0) == 3);
  CHECK(contains(run3, "  visit 913/visit-01   new        place-1"));
  CHECK(contains(run3, "  visit 914/visit-01   new        place-2"));
  CHECK(contains(run3, "  visit 915/visit-01   new        place-3"));
  CHECK(count_of(run3, "times ms: matching") == 3);
  CHECK(contains(run3, "ok 3 visits: new 3\r\n"));
  const std::string places = reply_to(first.output, 2);
  CHECK(contains(places, "  1 place-1: "));
  CHECK(contains(places, "  3 place-3: "));
  CHECK(contains(places, "ok 3 places"));
  CHECK(contains(reply_to(first.output, 3), "  place-1 -> place-2: 1 traversals"));
  CHECK(contains(reply_to(first.output, 3), "ok 2 connections"));
  const std::string visits = reply_to(first.output, 4);
  CHECK(contains(visits, "  >   4 9PR/visit-01"));
  CHECK(contains(visits, "ok 3 of 37 played"));
  CHECK(reply_to(first.output, 5) == "err run: \"lots\" is not a visit count (1..1000 or all)\r\n");
  CHECK(reply_to(first.output, 6) ==
        "err line 7: unknown command \"warp\" (help lists the commands)\r\n");
  CHECK(reply_to(first.output, 7) == "ok telemetry every 1 s\r\n");
  // With telemetry on, a visit's tlm line follows its lines.
  const std::string run1 = reply_to(first.output, 8);
  CHECK(contains(run1, "  visit 9PR/visit-01"));
  CHECK(contains(run1, "tlm visit label=9PR/visit-01 decision=new place=place-4 points="));
  CHECK(contains(run1, "ok 1 visit: new 1"));
  const std::string status = reply_to(first.output, 9);
  CHECK(contains(status, "  visits: 4 run; tour "));
  CHECK(contains(status, ": 4 of 37 played"));
  CHECK(contains(status, "  places 4, map connections 3, current place place-4"));
  CHECK(contains(status, "  console: 10 lines, 10 commands, 2 errors, 1 telemetry lines"));
  CHECK(contains(reply_to(first.output, 10),
                 "ok the next visit tests every model (current "
                 "place was place-4)"));
  const std::string perf = reply_to(first.output, 11);
  CHECK(contains(perf, "  matching        32 runs, mean "));
  CHECK(contains(perf, "  recognition     4 runs"));
  CHECK(reply_to(first.output, 12) == "ok bye\r\n");
  // Nothing after quit ran.
  CHECK(count_of(first.output, "  visit ") == 4);

  // The next session loads what the first one saved and goes on from the tour's start.
  const auto second = s.type("places\nrun 2\n", false);  // ends at the end of input
  INFO(second.output);
  REQUIRE(second.exit_code == 0);
  CHECK(contains(second.output, "models: 4 loaded ("));
  CHECK(contains(reply_to(second.output, 0), "ok 4 places"));
  const std::string run2 = reply_to(second.output, 1);
  CHECK(contains(run2, "  visit 913/visit-01   recognised place-1"));
  CHECK(contains(run2, "ok 2 visits: recognised 2"));
}

TEST_CASE("marvel --console plays the tour to its end and says so", "[firmware][console]") {
  Session s;
  const auto run = s.type("run all\nrun\nstatus\n", true);
  INFO(run.output);
  REQUIRE(run.exit_code == 0);
  const std::string all = reply_to(run.output, 0);
  CHECK(count_of(all, "times ms: matching") == 37);
  CHECK(contains(all, "ok 37 visits: "));
  CHECK(reply_to(run.output, 1) == "err run: all 37 visits of the tour have been played\r\n");
  CHECK(contains(reply_to(run.output, 2), ": 37 of 37 played"));
}

TEST_CASE("marvel --console with a console device that does not open exits 2 naming it",
          "[firmware][console]") {
  Session s;
  const fs::path toml = fs::path(s.board) / "board.toml";
  std::stringstream text;
  text << std::ifstream(toml).rdbuf();
  std::string board = text.str();
  const std::string from = "[devices.console]\nkind = \"stdio\"";
  const std::size_t at = board.find(from);
  REQUIRE(at != std::string::npos);
  board.replace(at, from.size(),
                "[devices.console]\nkind = \"serial\"\ndevice = \"/dev/marvel-no-such-tty\"\n"
                "baud = 115200");
  std::ofstream(toml) << board;
  const auto run = s.type("status\n", true);
  INFO(run.output);
  CHECK(run.exit_code == 2);
  CHECK(contains(run.output, "marvel: devices.console: "));
  CHECK(contains(run.output, "/dev/marvel-no-such-tty"));
}

TEST_CASE("marvel --console stops a run at a visit that fails and says which and why",
          "[firmware][console]") {
  Session s;
  // A two-visit tour whose second recording is broken.
  const fs::path tour = s.root / "broken-tour";
  fs::create_directories(tour / "913");
  fs::create_directories(tour / "914");
  fs::copy(s.tour / "913" / "visit-01", tour / "913" / "visit-01", fs::copy_options::recursive);
  fs::copy(s.tour / "914" / "visit-01", tour / "914" / "visit-01", fs::copy_options::recursive);
  std::ofstream(tour / "914" / "visit-01" / "sequence.toml") << "[sequence\nviews = 8\n";
  s.tour = tour;
  const auto run = s.type("run 3\nstatus\nquit\n", true);
  INFO(run.output);
  REQUIRE(run.exit_code == 0);  // the console itself is fine
  const std::string reply = reply_to(run.output, 0);
  CHECK(contains(reply, "  visit 913/visit-01   new        place-1"));
  CHECK(contains(reply, "err run: visit 914/visit-01 failed: "));
  CHECK(contains(reply, "sequence.toml"));
  CHECK(contains(reply, " (2 of 3 visits ran)\r\n"));
  CHECK(contains(reply_to(run.output, 1), "  places 1, "));
}

TEST_CASE("marvel --console: Ctrl-T reports the running visit, Ctrl-C stops it and keeps nothing",
          "[firmware][console]") {
  Session s;
  // All of it arrives at once: the real-time bytes are acted on during the first visit, ahead
  // of the lines before them; the lines after the Ctrl-C run after the run's reply.
  const auto out = s.type(
      "run 3\r\n\x14\x03"
      "status\r\nplaces\r\nrun 1\r\nquit\r\n",
      true);
  INFO(out.output);
  REQUIRE(out.exit_code == 0);
  const std::string run = reply_to(out.output, 0);
  CHECK(contains(run,
                 "tlm progress state=visit label=913/visit-01 run=1/3 phase=home view=0/8 "
                 "angle_deg=0.0 elapsed_s="));
  CHECK(contains(run, "  visit 913/visit-01   aborted    at home\r\n"));
  CHECK(contains(run,
                 "err run: aborted by the operator: visit 913/visit-01 stopped at home; nothing "
                 "of it was kept (0 of 3 visits ran)\r\n"));
  const std::string status = reply_to(out.output, 1);
  CHECK(contains(status, "  visits: 0 run; tour "));
  CHECK(contains(status, ": 0 of 37 played"));
  CHECK(contains(status, "  places 0, map connections 0, current place none"));
  CHECK(contains(status, " dropped, 1 aborts\r\n"));
  CHECK(reply_to(out.output, 2) == "ok 0 places\r\n");
  // The aborted visit was not made: it is the next one again.
  const std::string again = reply_to(out.output, 3);
  CHECK(contains(again, "  visit 913/visit-01   new        place-1"));
  CHECK(contains(again, "ok 1 visit: new 1"));
  CHECK(reply_to(out.output, 4) == "ok bye\r\n");
}

TEST_CASE(
    "marvel --console under a service manager: ready, each visit's status, keep-alive, "
    "stopping",
    "[firmware][console]") {
  Session s;
  marvel::test::NotifySocket manager("marvel-console-notify");
  manager.collect();
  // A 20 ms watchdog: a keep-alive at least every 10 ms, idle or in a visit.
  const auto out =
      s.type("run 3\r\nquit\r\n", true, {"NOTIFY_SOCKET=" + manager.name(), "WATCHDOG_USEC=20000"});
  INFO(out.output);
  REQUIRE(out.exit_code == 0);
  const std::vector<std::string> got = manager.received();
  REQUIRE(got.size() >= 6);
  CHECK(got.front() == "READY=1\nSTATUS=console ready; 0 places; visits from the recorded tour");
  CHECK(got.back() == "STOPPING=1");
  std::size_t keep_alives = 0;
  std::vector<std::string> statuses;
  for (const std::string& m : got) {
    if (m == "WATCHDOG=1") ++keep_alives;
    if (m.starts_with("STATUS=")) statuses.push_back(m.substr(7));
  }
  // Three visits take well over 30 ms here (about 50 ms each).
  CHECK(keep_alives >= 3);
  REQUIRE(statuses.size() == 3);
  CHECK(statuses[0].starts_with("visit 913/visit-01   new        place-1"));
  CHECK(statuses[2].starts_with("visit 915/visit-01   new        place-3"));

  // A malformed watchdog period is named, and the console serves without notifying.
  const auto bad =
      s.type("version\r\n", true, {"NOTIFY_SOCKET=" + manager.name(), "WATCHDOG_USEC=ten"});
  CHECK(bad.exit_code == 0);
  CHECK(contains(bad.output,
                 "marvel: service manager: WATCHDOG_USEC: \"ten\" is not a watchdog period in "
                 "microseconds (1..3600000000); it is not notified"));
  CHECK(contains(bad.output, "ok marvel 0.1.0"));
  CHECK(manager.received().empty());
}
