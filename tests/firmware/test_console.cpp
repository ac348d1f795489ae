// Unit tests of the operator console: line assembly, command dispatch, replies and congestion.
#include <catch2/catch.hpp>

#include <array>
#include <cstdio>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "console.hpp"
#include "marvel/drivers/can/can_console_link.hpp"
#include "marvel/drivers/can/can_router.hpp"
#include "marvel/drivers/can/loopback_bus.hpp"
#include "marvel/sim/memory_console_link.hpp"
#include "marvel/sim/sim_clock.hpp"

namespace {

using marvel::firmware::Console;
using marvel::firmware::ConsoleCommand;
using marvel::firmware::ConsoleReply;
using marvel::firmware::LineReader;

std::span<const std::byte> bytes_of(std::string_view s) {
  return std::as_bytes(std::span(s.data(), s.size()));
}

/// Every line the reader ends in `input`, as "text" or "!refusal".
std::vector<std::string> lines_of(LineReader& reader, std::string_view input) {
  std::vector<std::string> out;
  reader.feed(bytes_of(input), [&](const LineReader::Line& l) {
    std::string line = l.refusal.empty() ? "" : "!";
    line += l.refusal.empty() ? l.text : l.refusal;
    out.push_back(line);
  });
  return out;
}

std::string drain(marvel::hal::ConsoleLink& link) {
  std::string text;
  std::array<std::byte, 64> buf{};
  for (;;) {
    const auto n = link.read(buf);
    REQUIRE(n.has_value());
    if (*n == 0) return text;
    for (std::size_t i = 0; i < *n; ++i) text += static_cast<char>(buf[i]);
  }
}

/// A console with one command, `echo WORD...`, that answers its arguments, and `fail`.
struct Rig {
  marvel::sim::MemoryConsolePair pair = marvel::sim::make_memory_console_pair(1 << 16);
  marvel::sim::SimClock clock{1'000'000'000};
  std::vector<std::string> seen;
  Console console{
      *pair.a,
      clock,
      {{"echo", "echo WORD...", "answer the words", 1, 3,
        [this](std::span<const std::string_view> args, ConsoleReply& r) {
          std::string all;
          for (const std::string_view a : args) {
            all += '[';
            all += a;
            all += ']';
          }
          seen.push_back(all);
          r.line("data " + all);
          r.ok(std::to_string(args.size()));
        }},
       {"fail", "fail", "always an error", 0, 0,
        [](std::span<const std::string_view>, ConsoleReply& r) { r.error("fail: as asked"); }}}};

  /// Types `input` at the console and returns what it answered.
  std::string type(std::string_view input) {
    LineReader reader;
    reader.feed(bytes_of(input), [&](const LineReader::Line& l) { console.handle(l); });
    return drain(*pair.b);
  }
};

}  // namespace

TEST_CASE("console lines end at CR, LF or CR LF, with erase and tabs as a terminal sends them",
          "[console]") {
  LineReader reader;
  CHECK(lines_of(reader, "status\rrun 2\nplaces\r\nmap") ==
        std::vector<std::string>{"status", "run 2", "places"});
  CHECK(lines_of(reader, "\n") == std::vector<std::string>{"map"});  // continued across feeds
  CHECK(lines_of(reader, "stt\x08\x08tatus\r\n") == std::vector<std::string>{"status"});
  CHECK(lines_of(reader,
                 "ab\x7f\x7f\x7f\x7f"
                 "c\n") == std::vector<std::string>{"c"});
  CHECK(lines_of(reader, "run\t2\n") == std::vector<std::string>{"run 2"});
  // CR LF is one line end, CR CR two (an empty line between).
  CHECK(lines_of(reader, "a\r\r\nb\n") == std::vector<std::string>{"a", "", "b"});
}

TEST_CASE("console lines that are too long or hold control bytes are refused with the reason",
          "[console]") {
  LineReader reader;
  const std::string longest(LineReader::kMaxLineLength, 'x');
  CHECK(lines_of(reader, longest + "\n") == std::vector<std::string>{longest});
  const auto refused = lines_of(reader, longest + "yz\nnext\n");
  REQUIRE(refused.size() == 2);
  CHECK(refused[0] == "!line 2: 122 characters, longer than 120");
  CHECK(refused[1] == "next");
  // Erasing back below the limit does not take back what was lost beyond it.
  const auto erased = lines_of(reader, longest + "abc\x08\x08\x08\x08\n");
  REQUIRE(erased.size() == 1);
  CHECK(erased[0] == "!line 4: 123 characters, longer than 120");
  CHECK(lines_of(reader, "run\x01 2\n") ==
        std::vector<std::string>{"!line 5: byte 0x01 at column 4 is not printable ASCII"});
  CHECK(lines_of(reader, "caf\xc3\xa9\n") ==
        std::vector<std::string>{"!line 6: byte 0xc3 at column 4 is not printable ASCII"});
}

TEST_CASE("console commands get their arguments and answer data lines, then ok or err",
          "[console]") {
  Rig rig;
  CHECK(rig.type("echo a  b\r\n") == "  data [a][b]\r\nok 2\r\n");
  CHECK(rig.seen == std::vector<std::string>{"[a][b]"});
  CHECK(rig.type("fail\n") == "err fail: as asked\r\n");
  CHECK(rig.type("   \n") == "");  // an empty line is not answered
  CHECK(rig.type("echo\n") == "err echo: 0 arguments; usage: echo WORD...\r\n");
  CHECK(rig.type("echo 1 2 3 4\n") == "err echo: 4 arguments; usage: echo WORD...\r\n");
  CHECK(rig.type("reboot now\n") ==
        "err line 1: unknown command \"reboot\" (help lists the commands)\r\n");
  CHECK(rig.type("a b c d e f g h i\n") == "err line 1: more than 8 words\r\n");
  CHECK(rig.type("bad\x1b[A\n") ==
        "err line 1: byte 0x1b at column 4 is not printable ASCII; the line is ignored\r\n");
  CHECK(rig.seen.size() == 1);  // none of the refused lines ran a command
  const auto& k = rig.console.counters();
  CHECK(k.lines == 8);
  CHECK(k.errors == 6);
  CHECK(k.bytes_dropped == 0);
  CHECK_FALSE(rig.console.quit_requested());
}

TEST_CASE("console help lists every command and quit ends serve()", "[console]") {
  Rig rig;
  const std::string help = rig.type("help\n");
  // Usages are padded to 24 columns.
  CHECK(help.find("  echo WORD..." + std::string(12, ' ') + "answer the words\r\n") !=
        std::string::npos);
  CHECK(help.find("  fail ") != std::string::npos);
  CHECK(help.find("  quit ") != std::string::npos);
  CHECK(help.ends_with("ok 4 commands\r\n"));

  std::string input = "echo x\nquit\necho y\n";
  REQUIRE(rig.pair.b->write(bytes_of(input)).value() == input.size());
  int idles = 0;
  CHECK(rig.console.serve(1'000'000, [&] { return ++idles < 100; }) == 0);
  CHECK(rig.console.quit_requested());
  CHECK(drain(*rig.pair.b) == "  data [x]\r\nok 1\r\nok bye\r\n");  // nothing after quit
  CHECK(rig.seen.back() == "[x]");
}

TEST_CASE("console serve() ends when the link closes, or when idle says so", "[console]") {
  Rig rig;
  rig.pair.b->close();
  CHECK(rig.console.serve(1'000'000, [] { return true; }) == 0);  // the operator went away

  // A command that arrived before the close still runs; its reply cannot go out: exit 1.
  Rig late;
  const std::string input = "echo z\n";
  REQUIRE(late.pair.b->write(bytes_of(input)).value() == input.size());
  late.pair.b->close();
  CHECK(late.console.serve(1'000'000, [] { return true; }) == 1);
  CHECK(late.seen == std::vector<std::string>{"[z]"});

  Rig idle_rig;
  int idles = 0;
  CHECK(idle_rig.console.serve(1'000'000, [&] { return ++idles < 3; }) == 0);
  CHECK(idles == 3);
}

namespace {

/// A console whose `spin` command runs 20 steps of step_ns (simulated), calling poll_while_busy()
/// at each as a visit does, with the operator typing `typed[step]` on the other end before the
/// step; `echo WORD` answers its word. Ctrl-T answers "progress step=N".
struct BusyRig {
  marvel::sim::MemoryConsolePair pair = marvel::sim::make_memory_console_pair(1 << 16);
  marvel::sim::SimClock clock{1'000'000'000};
  std::vector<std::string> seen;
  std::map<int, std::string> typed;
  int step = -1;
  std::uint64_t step_ns = Console::kBusyPollNs;
  std::array<char, 32> progress{};
  Console console{*pair.a,
                  clock,
                  {{"spin", "spin", "a long command", 0, 0,
                    [this](std::span<const std::string_view>, ConsoleReply& r) {
                      for (step = 0; step < 20; ++step) {
                        if (const auto it = typed.find(step); it != typed.end()) {
                          REQUIRE(pair.b->write(bytes_of(it->second)).value() == it->second.size());
                        }
                        if (!console.poll_while_busy()) {
                          r.error("spin: aborted at step " + std::to_string(step));
                          return;
                        }
                        clock.advance_ns(step_ns);
                      }
                      step = -1;
                      r.ok("spun");
                    }},
                   {"echo", "echo WORD", "answer the word", 1, 1,
                    [this](std::span<const std::string_view> args, ConsoleReply& r) {
                      seen.emplace_back(args[0]);
                      r.ok(args[0]);
                    }}}};

  BusyRig() {
    console.set_progress_text([this] {
      const int n = std::snprintf(progress.data(), progress.size(), "progress step=%d", step);
      return std::string_view(progress.data(), static_cast<std::size_t>(n));
    });
  }
  /// Serves `input` for a few rounds and returns everything the console sent.
  std::string serve(std::string_view input) {
    REQUIRE(pair.b->write(bytes_of(input)).value() == input.size());
    int rounds = 0;
    CHECK(console.serve(1'000'000, [&] { return ++rounds < 5; }) == 0);
    return drain(*pair.b);
  }
};

}  // namespace

TEST_CASE("console Ctrl-C stops a running command, what was typed ahead of it does not run",
          "[console]") {
  BusyRig rig;
  rig.typed[3] = "echo a\r\n";  // typed ahead of the abort: discarded
  rig.typed[7] =
      "echo b\r\n\x03"
      "echo c\r\n";  // the abort at step 7, then a new line
  CHECK(rig.serve("spin\r\n") == "err spin: aborted at step 7\r\nok c\r\n");
  CHECK(rig.seen == std::vector<std::string>{"c"});
  CHECK(rig.console.counters().aborts == 1);
  CHECK(rig.console.counters().aborted_bytes == std::string("echo a\r\necho b\r\n").size());
  CHECK_FALSE(rig.console.abort_requested());  // cleared when the command ended
  // The next command runs to its end.
  rig.typed.clear();
  const std::string again = rig.serve("spin\r\n");
  CHECK(again == "ok spun\r\n");
}

TEST_CASE("console Ctrl-T answers at once while a command runs, lines wait for it to end",
          "[console]") {
  BusyRig rig;
  rig.typed[2] =
      "echo 1\r\n\x14"
      "echo 2\r\n";
  rig.typed[5] = "ec\x14ho 3\r\n";  // in the middle of a line: the line is unharmed
  const std::string out = rig.serve("spin\r\n");
  CHECK(out == "tlm progress step=2\r\ntlm progress step=5\r\nok spun\r\nok 1\r\nok 2\r\nok 3\r\n");
  CHECK(rig.seen == std::vector<std::string>{"1", "2", "3"});
  CHECK(rig.console.counters().telemetry_lines == 2);
  CHECK(rig.console.counters().aborts == 0);
}

TEST_CASE("console polls the link at most every kBusyPollNs while a command runs", "[console]") {
  BusyRig rig;
  rig.step_ns = Console::kBusyPollNs / 5;  // five steps per poll period
  rig.typed[1] = "\x14";                   // read at step 5, a poll period after step 0's read
  rig.typed[6] = "\x14";                   // read at step 10
  const std::string out = rig.serve("spin\r\n");
  CHECK(out == "tlm progress step=5\r\ntlm progress step=10\r\nok spun\r\n");
}

TEST_CASE("console without a running command: Ctrl-C discards the line typed so far", "[console]") {
  BusyRig rig;
  const std::string out = rig.serve(
      "echo lost\x03"
      "echo kept\r\n\x14\x03\r\n");
  // No reply to an abort with nothing running; the empty line after it has no reply either.
  CHECK(out == "ok kept\r\ntlm progress step=-1\r\n");
  CHECK(rig.seen == std::vector<std::string>{"kept"});
  CHECK(rig.console.counters().aborts == 2);
  CHECK(rig.console.counters().lines == 2);
}

TEST_CASE("console lines typed beyond the input buffer wait in the link, none lost", "[console]") {
  BusyRig rig;
  std::string many;
  for (int i = 0; i < 700; ++i) many += "echo z\r\n";  // 5600 bytes: more than the buffer holds
  REQUIRE(many.size() > Console::kInputCapacity);
  rig.typed[1] = many;
  const std::string out = rig.serve("spin\r\n");
  CHECK(out.starts_with("ok spun\r\n"));
  CHECK(rig.seen.size() == 700);
}

TEST_CASE("console output the link does not take within the timeout is dropped and counted",
          "[console]") {
  auto pair = marvel::sim::make_memory_console_pair(64);  // nobody reads end b
  marvel::sim::SimClock clock{1'000'000'000};
  Console console(*pair.a, clock, {});
  const std::string text(100, 'x');
  CHECK_FALSE(console.send(text));
  CHECK(console.counters().bytes_sent == 64);
  CHECK(console.counters().bytes_dropped == 36);
  CHECK(clock.now_ns() >= 1'000'000'000 + Console::kSendTimeoutNs);  // it waited, then gave up
  CHECK(console.telemetry("status up") == false);                    // still full
  CHECK(console.counters().telemetry_lines == 1);
  CHECK(console.counters().bytes_dropped == 36 + 15);
  // A closed peer ends the console's output for good.
  pair.b->close();
  CHECK_FALSE(console.send("y"));
}

namespace {

/// Simulated time whose sleeps serve the CAN links on the other end of the bus, as the
/// operator's machine would run while the robot waits (nested services do nothing).
class ServingClock final : public marvel::hal::Clock {
 public:
  [[nodiscard]] std::uint64_t now_ns() const noexcept override { return now_; }
  void sleep_until_ns(std::uint64_t deadline_ns) noexcept override {
    if (deadline_ns > now_) now_ = deadline_ns;
    for (marvel::drivers::can::CanConsoleLink* link : links) (void)link->service();
  }
  /// Time passing without a sleep (work being done): nothing is served.
  void advance_ns(std::uint64_t delta_ns) noexcept { now_ += delta_ns; }
  std::vector<marvel::drivers::can::CanConsoleLink*> links;

 private:
  std::uint64_t now_ = 1'000'000'000;
};

/// The robot's and the operator's ISO-TP ends of a CAN console (0x7E8 / 0x7E0) on one loopback
/// bus, on a ServingClock that serves the ends in `served`.
struct CanPair {
  enum class Served { both, operator_only };
  explicit CanPair(Served served, std::uint8_t operator_block_size = 0) {
    namespace can = marvel::drivers::can;
    can::IsoTpParams robot_params;
    robot_params.tx_id = 0x7E8;
    robot_params.rx_id = 0x7E0;
    can::IsoTpParams operator_params;
    operator_params.tx_id = 0x7E0;
    operator_params.rx_id = 0x7E8;
    operator_params.block_size = operator_block_size;
    auto r = can::CanConsoleLink::open(robot_router, clock, robot_params);
    auto o = can::CanConsoleLink::open(operator_router, clock, operator_params);
    REQUIRE(r.has_value());
    REQUIRE(o.has_value());
    robot = std::move(*r);
    op = std::move(*o);
    clock.links = {op.get()};
    if (served == Served::both) clock.links.push_back(robot.get());
  }
  /// What the robot sent the operator, read until it ends with `last` (or 1000 reads).
  std::string answer_until(std::string_view last) {
    std::string answer;
    std::array<std::byte, 64> buf{};
    for (int i = 0; i < 1000 && !answer.ends_with(last); ++i) {
      REQUIRE(op->wait_readable(1'000'000).has_value());
      const auto n = op->read(buf);
      REQUIRE(n.has_value());
      for (std::size_t k = 0; k < *n; ++k) answer += static_cast<char>(buf[k]);
    }
    return answer;
  }
  marvel::drivers::can::LoopbackBus bus;
  marvel::drivers::can::CanRouter robot_router{*bus.endpoint()};
  marvel::drivers::can::CanRouter operator_router{*bus.endpoint()};
  ServingClock clock;
  std::unique_ptr<marvel::drivers::can::CanConsoleLink> robot;
  std::unique_ptr<marvel::drivers::can::CanConsoleLink> op;
};

}  // namespace

TEST_CASE("the console over ISO-TP on a CAN bus: commands in, multi-frame replies out",
          "[console][can]") {
  CanPair can(CanPair::Served::both, 4);  // flow control after every 4 consecutive frames
  auto& op = can.op;
  auto& robot = can.robot;
  std::vector<std::string> seen;
  Console console(*robot, can.clock,
                  {{"echo", "echo WORD...", "answer the words", 1, 3,
                    [&](std::span<const std::string_view> args, ConsoleReply& r) {
                      seen.emplace_back(args[0]);
                      r.ok(std::string(args[0]));
                    }}});
  // A command longer than a single frame, then help (a reply of many frames), then quit.
  const std::string typed = "echo a-word-longer-than-seven-bytes\r\nhelp\r\nquit\r\n";
  REQUIRE(op->write(bytes_of(typed)).value() == typed.size());
  REQUIRE(op->flush(1'000'000'000).value());
  CHECK(console.serve(1'000'000, [] { return true; }) == 0);
  CHECK(console.quit_requested());
  CHECK(seen == std::vector<std::string>{"a-word-longer-than-seven-bytes"});

  const std::string answer = can.answer_until("ok bye\r\n");
  CHECK(answer.starts_with("ok a-word-longer-than-seven-bytes\r\n"));
  CHECK(answer.find("  echo WORD...") != std::string::npos);
  CHECK(answer.find("ok 3 commands\r\n") != std::string::npos);
  CHECK(answer.ends_with("ok bye\r\n"));
  CHECK(console.counters().bytes_dropped == 0);
  CHECK(robot->counters().tx.messages >= 3);
}

TEST_CASE("the CAN console takes a multi-frame command while a command runs (flow control)",
          "[console][can]") {
  // The robot's sleeps (sending replies) serve the operator's end; the robot's own end is
  // served by the console alone.
  CanPair can(CanPair::Served::operator_only);
  auto& op = can.op;
  auto& clock = can.clock;
  std::vector<std::string> seen;
  int polls = 0;
  Console* running = nullptr;
  Console console(
      *can.robot, clock,
      {{"spin", "spin", "2 s of work, polling as a visit does", 0, 0,
        [&](std::span<const std::string_view>, ConsoleReply& r) {
          for (int step = 0; step < 400; ++step) {  // 400 x 5 ms: twice N_Bs
            if (step == 2) {
              // The operator sends a command of several frames (FF, then CFs after the FC).
              const std::string typed = "echo sent-while-the-robot-was-busy\r\n\x14";
              REQUIRE(op->write(bytes_of(typed)).value() == typed.size());
            }
            REQUIRE(op->service().has_value());  // the operator's machine runs meanwhile
            ++polls;
            if (!running->poll_while_busy()) return r.error("spin: aborted");
            clock.advance_ns(Console::kBusyPollNs);
          }
          r.ok("spun");
        }},
       {"echo", "echo WORD", "answer the word", 1, 1,
        [&](std::span<const std::string_view> args, ConsoleReply& r) {
          seen.emplace_back(args[0]);
          r.ok(std::string(args[0]));
        }}});
  running = &console;
  const std::string start = "spin\r\n";
  REQUIRE(op->write(bytes_of(start)).value() == start.size());
  REQUIRE(op->flush(100'000'000).value_or(false));  // one frame: no flow control needed
  int rounds = 0;
  CHECK(console.serve(1'000'000, [&] {
    (void)op->service();
    return ++rounds < 50;
  }) == 0);
  CHECK(polls == 400);
  // The robot answered the operator's first frame with flow control during the 2 s command, so
  // the operator's sender did not time out, and the command ran after it.
  CHECK(op->counters().tx.n_bs_timeouts == 0);
  CHECK(seen == std::vector<std::string>{"sent-while-the-robot-was-busy"});
  CHECK(can.answer_until("ok sent-while-the-robot-was-busy\r\n") ==
        "tlm progress\r\nok spun\r\nok sent-while-the-robot-was-busy\r\n");
}
