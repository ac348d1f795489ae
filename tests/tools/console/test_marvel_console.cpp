// marvel-console against the firmware over a serial line: marvel --console on one pty, the
// client on another, a null-modem cable between their masters played by this test.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "recorded_tour.hpp"
#include "run_program.hpp"

extern char** environ;

namespace fs = std::filesystem;

namespace {

bool contains(std::string_view text, std::string_view part) {
  return text.find(part) != std::string_view::npos;
}

/// A pseudo-terminal: the master's descriptor and the slave's path.
struct Pty {
  int master = -1;
  std::string slave;
  Pty() {
    master = ::posix_openpt(O_RDWR | O_NOCTTY);
    REQUIRE(master >= 0);
    REQUIRE(::grantpt(master) == 0);
    REQUIRE(::unlockpt(master) == 0);
    slave = ::ptsname(master);
  }
  ~Pty() { ::close(master); }
};

/// Two ptys whose masters are joined: what one slave's user writes, the other's reads.
class NullModem {
 public:
  NullModem() : relay_([this] { run(); }) {}
  ~NullModem() {
    stop_ = true;
    relay_.join();
  }
  const std::string& robot_end() const { return a_.slave; }
  const std::string& operator_end() const { return b_.slave; }

 private:
  void run() {
    std::array<char, 512> buf{};
    while (!stop_) {
      std::array<pollfd, 2> fds{{{a_.master, POLLIN, 0}, {b_.master, POLLIN, 0}}};
      if (::poll(fds.data(), fds.size(), 10) <= 0) continue;
      for (int i = 0; i < 2; ++i) {
        if ((fds[i].revents & POLLIN) == 0) {
          // A slave nobody holds open yet reads as a hang-up: wait for it.
          if (fds[i].revents & POLLHUP) std::this_thread::sleep_for(std::chrono::milliseconds(5));
          continue;
        }
        const ssize_t n = ::read(fds[i].fd, buf.data(), buf.size());
        if (n <= 0) continue;
        const int to = i == 0 ? b_.master : a_.master;
        for (ssize_t off = 0; off < n;) {
          const ssize_t w = ::write(to, buf.data() + off, static_cast<std::size_t>(n - off));
          if (w <= 0) break;
          off += w;
        }
      }
    }
  }
  Pty a_, b_;
  std::atomic<bool> stop_{false};
  std::thread relay_;  // last: starts after the ptys exist
};

/// A program (`marvel` unless named) started in the background, its output into a file.
struct Background {
  pid_t pid = -1;
  fs::path log;
  Background(const std::vector<std::string>& args, fs::path log_file,
             const std::string& program = MARVEL_EXE)
      : log(std::move(log_file)) {
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    std::vector<char*> argv;
    std::vector<std::string> all{program};
    all.insert(all.end(), args.begin(), args.end());
    for (std::string& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    REQUIRE(::posix_spawn(&pid, program.c_str(), &actions, nullptr, argv.data(), environ) == 0);
    posix_spawn_file_actions_destroy(&actions);
  }
  /// The exit status within `seconds`, else -1 (then killed).
  int wait(int seconds) {
    for (int i = 0; i < seconds * 100; ++i) {
      int status = 0;
      if (::waitpid(pid, &status, WNOHANG) == pid) {
        pid = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return -1;
  }
  /// Waits up to `seconds` for `text` in the output.
  bool shows(std::string_view text, int seconds) const {
    for (int i = 0; i < seconds * 100; ++i) {
      if (contains(output(), text)) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  }
  ~Background() {
    if (pid > 0) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
  }
  std::string output() const {
    std::stringstream s;
    s << std::ifstream(log).rdbuf();
    return s.str();
  }
};

/// boards/host-sim with its console on the serial `tty` and its models in `root`/board/models.
fs::path serial_board(const fs::path& root, const std::string& tty) {
  std::stringstream text;
  text << std::ifstream(fs::path(MARVEL_SOURCE_DIR) / "boards" / "host-sim" / "board.toml").rdbuf();
  std::string board = text.str();
  const std::string from = "[devices.console]\nkind = \"stdio\"";
  const std::size_t at = board.find(from);
  REQUIRE(at != std::string::npos);
  std::string to = "[devices.console]\nkind = \"serial\"\ndevice = \"";
  to += tty;
  to += "\"\nbaud = 115200";
  board.replace(at, from.size(), to);
  const std::string storage = "directory = \"../../var/host-sim\"";
  const std::size_t st = board.find(storage);
  REQUIRE(st != std::string::npos);
  board.replace(st, storage.size(), "directory = \"models\"");
  fs::create_directories(root / "board");
  std::ofstream(root / "board" / "board.toml") << board;
  return root / "board";
}

}  // namespace

TEST_CASE("marvel-console drives marvel --console over a serial line", "[tools][console]") {
  const fs::path tour = marvel::test::recorded_tour_or_skip();
  const fs::path root = fs::temp_directory_path() / "marvel-console-tool-test";
  fs::remove_all(root);
  fs::create_directories(root);
  NullModem cable;
  const fs::path board_dir = serial_board(root, cable.robot_end());
  Background robot({"--board", board_dir.string(), "--tour", tour.string(), "--console", "--fresh"},
                   root / "marvel.log");
  // The robot's banner goes out as soon as it starts; the client sends after that, so give the
  // firmware a moment to open its end of the line.
  for (int i = 0; i < 500 && !contains(robot.output(), "console"); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }

  // Interactive: lines from standard input, everything the robot sends printed; it ends at the
  // end of input once both lines are answered.
  std::ofstream(root / "typed.txt") << "version\nstatus\n";
  const auto typed = marvel::test::run_program(
      MARVEL_CONSOLE_EXE, {"--serial", cable.operator_end(), "--timeout", "30"},
      (root / "typed.txt").string());
  INFO(typed.output);
  CHECK(typed.exit_code == 0);
  CHECK(contains(typed.output, "ok marvel 0.1.0, board host-sim"));
  CHECK(contains(typed.output, "  visits: 0 run; tour "));
  CHECK(contains(typed.output, "ok telemetry off"));

  const auto session = marvel::test::run_program(
      MARVEL_CONSOLE_EXE, {"--serial", cable.operator_end(), "--timeout", "60", "-c", "version",
                           "-c", "run 2", "-c", "places", "-c", "warp 9", "-c", "quit"});
  INFO(session.output);
  INFO(robot.output());
  CHECK(session.exit_code == 1);  // one command (warp) was answered with err
  CHECK(contains(session.output, "ok marvel 0.1.0, board host-sim"));
  CHECK(contains(session.output, "  visit 913/visit-01   new        place-1"));
  CHECK(contains(session.output, "ok 2 visits: new 2"));
  CHECK(contains(session.output, "ok 2 places"));
  CHECK(contains(session.output, "err line 6: unknown command \"warp\""));
  CHECK(contains(session.output, "ok bye"));
  CHECK(robot.wait(30) == 0);
  CHECK(fs::exists(root / "board" / "models" / "models.mdb"));
}

TEST_CASE("marvel-console: Ctrl-C while a run is answered stops the robot's visit",
          "[tools][console]") {
  const fs::path tour = marvel::test::recorded_tour_or_skip();
  const fs::path root = fs::temp_directory_path() / "marvel-console-abort-test";
  fs::remove_all(root);
  fs::create_directories(root);
  NullModem cable;
  const fs::path board = serial_board(root, cable.robot_end());
  Background robot({"--board", board.string(), "--tour", tour.string(), "--console", "--fresh"},
                   root / "marvel.log");
  REQUIRE(robot.shows("console", 5));
  // The whole tour takes seconds: interrupt it once the first visit has been reported.
  Background client(
      {"--serial", cable.operator_end(), "--timeout", "60", "-c", "telemetry on", "-c", "run all"},
      root / "client.log", MARVEL_CONSOLE_EXE);
  REQUIRE(client.shows("tlm visit label=913/visit-01", 30));
  ::kill(client.pid, SIGINT);
  CHECK(client.wait(30) == 1);  // the run was answered with err
  INFO(client.output());
  INFO(robot.output());
  CHECK(contains(client.output(), "marvel-console: abort sent (Ctrl-C again to quit)"));
  CHECK(contains(client.output(), "err run: aborted by the operator: visit "));
  CHECK(contains(client.output(), "; nothing of it was kept ("));
  CHECK_FALSE(contains(client.output(), "ok 37 visits"));
  // The robot goes on: progress (Ctrl-T) answers at once, status counts the abort.
  const auto after = marvel::test::run_program(
      MARVEL_CONSOLE_EXE, {"--serial", cable.operator_end(), "--timeout", "30", "-c", "progress",
                           "-c", "status", "-c", "quit"});
  INFO(after.output);
  CHECK(after.exit_code == 0);
  CHECK(contains(after.output, "tlm progress state=idle visits="));
  CHECK(contains(after.output, " dropped, 1 aborts"));
  CHECK(robot.wait(30) == 0);
  CHECK(fs::exists(root / "board" / "models" / "models.mdb"));
}

TEST_CASE("marvel-console names what is wrong with its transport", "[tools][console]") {
  const auto none = marvel::test::run_program(MARVEL_CONSOLE_EXE, {"-c", "status"});
  CHECK(none.exit_code == 2);
  CHECK(contains(none.output, "give exactly one of --serial, --can and --slcan"));
  const auto missing = marvel::test::run_program(
      MARVEL_CONSOLE_EXE, {"--serial", "/dev/marvel-no-such-tty", "-c", "status"});
  CHECK(missing.exit_code == 2);
  CHECK(contains(missing.output, "/dev/marvel-no-such-tty at 115200 bit/s: device_not_found"));
  const auto bad_id =
      marvel::test::run_program(MARVEL_CONSOLE_EXE, {"--can", "can0", "--tx-id", "4096"});
  CHECK(bad_id.exit_code == 2);
  CHECK(contains(bad_id.output, "--tx-id"));
}
