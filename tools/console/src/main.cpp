// marvel-console: the operator's end of the robot's console, over a serial tty or ISO-TP on CAN.
#include <poll.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <CLI/CLI.hpp>

#include "marvel/drivers/can/can_console_link.hpp"
#include "marvel/drivers/can/can_router.hpp"
#include "marvel/drivers/can/open_can_bus.hpp"
#include "marvel/drivers/fd_console_link.hpp"
#include "marvel/drivers/monotonic_clock.hpp"
#include "marvel/hal/console_link.hpp"

namespace {

namespace can = marvel::drivers::can;
namespace hal = marvel::hal;

constexpr int kExitOk = 0;
constexpr int kExitCommandFailed = 1;  ///< A command was answered with err.
constexpr int kExitLinkError = 2;      ///< The link could not open or failed.
constexpr int kExitTimeout = 3;        ///< A command got no status line in time.
constexpr int kExitInterrupted = 130;  ///< Ctrl-C twice while waiting (or once when idle).
constexpr std::uint64_t kPollNs = 20'000'000;

/// The robot's real-time bytes (docs/console.md), sent for the words `abort` and `progress`.
constexpr char kAbortByte = 0x03;
constexpr char kProgressByte = 0x14;

/// SIGINT (Ctrl-C) count: the waiting loops look at it at least every kPollNs.
volatile std::sig_atomic_t g_interrupts = 0;
extern "C" void on_interrupt(int /*signal*/) { g_interrupts = g_interrupts + 1; }

/// The real-time byte a typed word stands for, or 0 for a command line.
char real_time_byte(std::string_view command) {
  while (!command.empty() && command.back() == ' ') command.remove_suffix(1);
  while (!command.empty() && command.front() == ' ') command.remove_prefix(1);
  if (command == "abort") return kAbortByte;
  if (command == "progress") return kProgressByte;
  return 0;
}

/// The link and what it runs on (the CAN bus and its router when over CAN).
struct Connection {
  std::unique_ptr<can::CanBus> bus;
  std::unique_ptr<can::CanRouter> router;
  std::unique_ptr<hal::ConsoleLink> link;
};

/// Splits the robot's byte stream into lines (CR LF or LF), printing each as it completes.
class LinePrinter {
 public:
  /// Feeds bytes; returns the status lines (`ok...`, `err ...`) completed in them.
  std::vector<std::string> feed(std::span<const std::byte> bytes) {
    std::vector<std::string> status;
    for (const std::byte b : bytes) {
      const char c = static_cast<char>(b);
      if (c == '\r') continue;
      if (c != '\n') {
        partial_ += c;
        continue;
      }
      std::printf("%s\n", partial_.c_str());
      if (partial_.starts_with("ok") || partial_.starts_with("err ")) status.push_back(partial_);
      partial_.clear();
    }
    std::fflush(stdout);
    return status;
  }

 private:
  std::string partial_;
};

std::string error_text(hal::Error e) { return std::string(hal::to_string(e)); }

/// Sends all of `text` within `deadline_ns`. False (with a message) when the link fails or
/// stays congested.
bool send_all(hal::ConsoleLink& link, hal::Clock& clock, std::string_view text,
              std::uint64_t deadline_ns) {
  const auto bytes = std::as_bytes(std::span(text.data(), text.size()));
  std::size_t sent = 0;
  while (sent < bytes.size()) {
    const auto n = link.write(bytes.subspan(sent));
    if (!n) {
      std::fprintf(stderr, "marvel-console: sending: %s\n", error_text(n.error()).c_str());
      return false;
    }
    sent += *n;
    if (*n == 0) {
      if (clock.now_ns() >= deadline_ns) {
        std::fprintf(stderr, "marvel-console: sending: the link stayed congested\n");
        return false;
      }
      (void)link.flush(kPollNs);
    }
  }
  const auto flushed = link.flush(deadline_ns > clock.now_ns() ? deadline_ns - clock.now_ns() : 0);
  if (!flushed || !*flushed) {
    std::fprintf(
        stderr, "marvel-console: sending: %s\n",
        flushed ? "the robot took no flow control in time" : error_text(flushed.error()).c_str());
    return false;
  }
  return true;
}

/// Reads what is available into `printer`; the status lines completed. Empty optional when the
/// link failed (closed: the robot ended the session).
std::optional<std::vector<std::string>> receive(hal::ConsoleLink& link, LinePrinter& printer,
                                                std::uint64_t wait_ns) {
  const auto readable = link.wait_readable(wait_ns);
  if (!readable) {
    if (readable.error() != hal::Error::closed) {
      std::fprintf(stderr, "marvel-console: receiving: %s\n", error_text(readable.error()).c_str());
    }
    return std::nullopt;
  }
  std::vector<std::string> status;
  std::array<std::byte, 512> buf{};
  for (;;) {
    const auto n = link.read(buf);
    if (!n) return std::nullopt;
    if (*n == 0) return status;
    for (std::string& s : printer.feed(std::span<const std::byte>(buf.data(), *n))) {
      status.push_back(std::move(s));
    }
  }
}

/// Batch mode: each command in turn, waiting for its status line (`abort` and `progress` are
/// sent as the real-time bytes, without waiting). A Ctrl-C while waiting sends the abort byte.
int run_commands(hal::ConsoleLink& link, hal::Clock& clock, const std::vector<std::string>& cmds,
                 double timeout_s) {
  LinePrinter printer;
  const auto timeout_ns = static_cast<std::uint64_t>(timeout_s * 1e9);
  int code = kExitOk;
  for (const std::string& cmd : cmds) {
    const std::uint64_t deadline = clock.now_ns() + timeout_ns;
    if (const char byte = real_time_byte(cmd); byte != 0) {
      // Acted on at once by the robot and never answered with a status line.
      if (!send_all(link, clock, std::string_view(&byte, 1), deadline)) return kExitLinkError;
      continue;
    }
    std::string line = cmd;
    line += "\r\n";
    if (!send_all(link, clock, line, deadline)) return kExitLinkError;
    bool answered = false;
    int interrupts_seen = g_interrupts;
    while (!answered) {
      if (g_interrupts != interrupts_seen) {
        // The first Ctrl-C stops the robot's running command, whose answer then ends it.
        if (g_interrupts > 1) return kExitInterrupted;
        interrupts_seen = g_interrupts;
        std::fprintf(stderr, "marvel-console: abort sent (Ctrl-C again to quit)\n");
        if (!send_all(link, clock, std::string_view(&kAbortByte, 1), deadline)) {
          return kExitLinkError;
        }
      }
      if (clock.now_ns() >= deadline) {
        std::fprintf(stderr, "marvel-console: \"%s\": no ok or err line within %.0f s\n",
                     cmd.c_str(), timeout_s);
        return kExitTimeout;
      }
      const auto status = receive(link, printer, kPollNs);
      if (!status) {
        // The robot ended the session: fine after quit, a failure otherwise.
        if (cmd == "quit") return code;
        std::fprintf(stderr, "marvel-console: \"%s\": the link closed before the answer\n",
                     cmd.c_str());
        return kExitLinkError;
      }
      for (const std::string& s : *status) {
        answered = true;
        if (s.starts_with("err ")) code = kExitCommandFailed;
      }
    }
  }
  // Whatever the last command left (telemetry, the end of a reply) is shown.
  (void)receive(link, printer, kPollNs);
  return code;
}

/// Interactive mode: lines typed on standard input go to the robot (the words `abort` and
/// `progress` as the real-time bytes, at once); everything it sends is printed as it arrives
/// (replies, telemetry). Ends at the end of input, after waiting
/// `timeout_s` at most for the last answer, or when the robot ends the session.
int interact(hal::ConsoleLink& link, hal::Clock& clock, double timeout_s) {
  LinePrinter printer;
  std::string typed;
  bool input_open = true;
  std::size_t waiting = 0;  ///< Commands sent and not answered yet.
  std::uint64_t end_ns = 0;
  int interrupts_seen = 0;
  for (;;) {
    if (g_interrupts != interrupts_seen) {
      // Ctrl-C while an answer is awaited stops the robot's command; otherwise (or twice) quit.
      if (waiting == 0 || g_interrupts > 1) return kExitInterrupted;
      interrupts_seen = g_interrupts;
      std::fprintf(stderr, "marvel-console: abort sent (Ctrl-C again to quit)\n");
      if (!send_all(link, clock, std::string_view(&kAbortByte, 1),
                    clock.now_ns() + 5'000'000'000ULL)) {
        return kExitLinkError;
      }
    }
    if (input_open) {
      pollfd pfd{0, POLLIN, 0};
      if (::poll(&pfd, 1, 0) > 0) {
        std::array<char, 256> buf{};
        const ssize_t n = ::read(0, buf.data(), buf.size());
        if (n <= 0) {
          input_open = false;
          end_ns = clock.now_ns() + static_cast<std::uint64_t>(timeout_s * 1e9);
        }
        for (ssize_t i = 0; i < n; ++i) {
          typed += buf[static_cast<std::size_t>(i)];
          if (buf[static_cast<std::size_t>(i)] != '\n') continue;
          std::string line = typed.substr(0, typed.size() - 1);
          typed.clear();
          if (!line.empty() && line.back() == '\r') line.pop_back();
          const char byte = real_time_byte(line);
          if (byte != 0) {
            line.assign(1, byte);  // acted on at once, never answered with a status line
          } else {
            line += "\r\n";
          }
          if (!send_all(link, clock, line, clock.now_ns() + 5'000'000'000ULL)) {
            return kExitLinkError;
          }
          // The robot answers every line but an empty one with one status line.
          if (byte == 0 && line.find_first_not_of(" \t\r\n") != std::string::npos) ++waiting;
        }
      }
    }
    const auto status = receive(link, printer, kPollNs);
    if (!status) return kExitOk;  // the robot ended the session
    waiting -= std::min(waiting, status->size());
    if (!input_open && (waiting == 0 || clock.now_ns() >= end_ns)) {
      return waiting == 0 ? kExitOk : kExitTimeout;
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "marvel-console: the operator's end of the robot's console (docs/console.md). Commands "
      "given with -c run in turn, each waiting for its ok or err line; without -c, lines "
      "typed on standard input are sent and everything the robot sends is printed. The words "
      "abort and progress send Ctrl-C and Ctrl-T, which the robot acts on at once; Ctrl-C "
      "while an answer is awaited sends the abort, twice quits (exit 130).",
      "marvel-console"};
  std::string serial;
  unsigned baud = 115200;
  app.add_option("--serial", serial, "serial tty of the robot's console, e.g. /dev/ttyUSB0");
  app.add_option("--baud", baud, "serial line rate (bit/s)");
  std::string can_interface;
  app.add_option("--can", can_interface, "SocketCAN interface of the robot's CAN console");
  std::string slcan_tty;
  app.add_option("--slcan", slcan_tty, "LAWICEL serial CAN adapter, e.g. /dev/ttyACM0");
  unsigned tx_id = 0x7E0;
  unsigned rx_id = 0x7E8;
  app.add_option("--tx-id", tx_id, "CAN id this end sends on: the robot's rx_id (0x7E0)")
      ->check(CLI::Range(0u, 0x7FFu));
  app.add_option("--rx-id", rx_id, "CAN id this end listens on: the robot's tx_id (0x7E8)")
      ->check(CLI::Range(0u, 0x7FFu));
  std::vector<std::string> commands;
  app.add_option("-c,--command", commands, "a command to run (repeatable)");
  double timeout_s = 60.0;
  app.add_option("--timeout", timeout_s, "seconds to wait for each answer")
      ->check(CLI::PositiveNumber);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitOk : kExitLinkError;
  }
  const int transports =
      (serial.empty() ? 0 : 1) + (can_interface.empty() ? 0 : 1) + (slcan_tty.empty() ? 0 : 1);
  if (transports != 1) {
    std::fprintf(stderr, "marvel-console: give exactly one of --serial, --can and --slcan\n");
    return kExitLinkError;
  }

  struct sigaction interrupt {};
  interrupt.sa_handler = on_interrupt;
  sigemptyset(&interrupt.sa_mask);
  ::sigaction(SIGINT, &interrupt, nullptr);

  marvel::drivers::MonotonicClock clock;
  Connection c;
  if (!serial.empty()) {
    auto link = marvel::drivers::FdConsoleLink::open_tty(serial, baud);
    if (!link) {
      std::fprintf(stderr, "marvel-console: %s at %u bit/s: %s\n", serial.c_str(), baud,
                   error_text(link.error()).c_str());
      return kExitLinkError;
    }
    c.link = std::make_unique<marvel::drivers::FdConsoleLink>(std::move(*link));
  } else {
    can::CanBusConfig config;
    if (!can_interface.empty()) {
      config.kind = can::CanBusKind::socketcan;
      config.socketcan.interface = can_interface;
    } else {
      config.kind = can::CanBusKind::slcan;
      config.slcan.tty = slcan_tty;
    }
    const std::string where = can_interface.empty() ? slcan_tty : can_interface;
    auto bus = can::open_can_bus(config);
    if (!bus) {
      std::fprintf(stderr, "marvel-console: CAN bus %s: %s\n", where.c_str(),
                   error_text(bus.error()).c_str());
      return kExitLinkError;
    }
    c.bus = std::move(*bus);
    c.router = std::make_unique<can::CanRouter>(*c.bus);
    can::IsoTpParams params;
    params.tx_id = tx_id;
    params.rx_id = rx_id;
    auto link = can::CanConsoleLink::open(*c.router, clock, params);
    if (!link) {
      std::fprintf(stderr, "marvel-console: ISO-TP on %s (tx 0x%X, rx 0x%X): %s\n", where.c_str(),
                   tx_id, rx_id, error_text(link.error()).c_str());
      return kExitLinkError;
    }
    c.link = std::move(*link);
  }
  return commands.empty() ? interact(*c.link, clock, timeout_s)
                          : run_commands(*c.link, clock, commands, timeout_s);
}
