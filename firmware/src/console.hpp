// The operator console: command lines read from a hal::ConsoleLink, replies and telemetry lines.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "marvel/hal/clock.hpp"
#include "marvel/hal/console_link.hpp"

namespace marvel::firmware {

/// Real-time bytes (docs/console.md): acted on as soon as the console reads them, even while a
/// command runs and ahead of the lines received before them; never part of a line.
inline constexpr unsigned char kAbortByte = 0x03;     ///< Ctrl-C: stop the running command.
inline constexpr unsigned char kProgressByte = 0x14;  ///< Ctrl-T: one `tlm progress` line now.

/// Splits a console byte stream into command lines. A line ends at CR, LF or CR LF (what
/// terminals send for Enter); backspace (0x08) and DEL (0x7f) remove the character before them,
/// as typed on a terminal; a tab counts as a space. A line longer than kMaxLineLength, or one
/// holding any other control byte or a byte above 0x7e, is refused as a whole when it ends,
/// with the reason (line number, byte and column). No allocation.
class LineReader {
 public:
  static constexpr std::size_t kMaxLineLength = 120;

  struct Line {
    std::uint64_t number = 0;  ///< Lines ended so far, this one included (from 1).
    std::string_view text;     ///< Without its terminator; valid until the next feed().
    std::string_view refusal;  ///< Why the line was refused; empty when it was accepted.
  };

  /// Forgets the line typed so far (what an abort does to it); the line count stays.
  void discard() noexcept;

  /// Consumes `bytes`, calling `on_line(const Line&)` for every line that ends in them.
  template <class OnLine>
  void feed(std::span<const std::byte> bytes, OnLine&& on_line) {
    for (const std::byte b : bytes) {
      const auto c = static_cast<unsigned char>(b);
      if (c == '\n' && after_cr_) {  // the LF of a CR LF
        after_cr_ = false;
        continue;
      }
      after_cr_ = c == '\r';
      if (c == '\r' || c == '\n') {
        on_line(end_line());
        continue;
      }
      take(c);
    }
  }

 private:
  void take(unsigned char c) noexcept;
  Line end_line() noexcept;

  std::array<char, kMaxLineLength> text_{};
  std::size_t length_ = 0;
  std::size_t columns_ = 0;  ///< Characters on this line so far (beyond the buffer too).
  std::size_t longest_ = 0;  ///< Most characters the line had (erasing does not undo overflow).
  int bad_byte_ = -1;        ///< First refused byte of the line, -1 if none.
  std::size_t bad_column_ = 0;
  bool after_cr_ = false;
  std::uint64_t lines_ = 0;
  std::array<char, 96> refusal_{};
};

/// What a command answers: data lines (sent indented by two spaces, so that they never start
/// like a status or a telemetry line), then exactly one status line, `ok[ text]` or
/// `err <text>`. The text buffer is reserved once, so replies within it allocate nothing.
class ConsoleReply {
 public:
  ConsoleReply();
  void line(std::string_view text);
  void ok(std::string_view text = {});
  void error(std::string_view text);
  /// The reply so far, lines ended by CR LF.
  [[nodiscard]] std::string_view text() const noexcept { return text_; }
  [[nodiscard]] bool finished() const noexcept { return finished_; }
  /// The reply ended with error().
  [[nodiscard]] bool failed() const noexcept { return failed_; }
  void clear() noexcept;

 private:
  void append(std::string_view prefix, std::string_view text);
  std::string text_;
  bool finished_ = false;
  bool failed_ = false;
};

/// A command the console runs: `name`, `usage` and a one-line `summary` for `help`, the number
/// of arguments it takes (words after the name), and the handler, which must finish the reply
/// with ok() or error().
struct ConsoleCommand {
  std::string_view name;
  std::string_view usage;
  std::string_view summary;
  std::size_t min_args = 0;
  std::size_t max_args = 0;
  std::function<void(std::span<const std::string_view> args, ConsoleReply& reply)> run;
};

/// What a console session counted.
struct ConsoleCounters {
  std::uint64_t lines = 0;            ///< Lines received.
  std::uint64_t commands = 0;         ///< Lines that ran a command.
  std::uint64_t errors = 0;           ///< Replies that were `err` (refused lines included).
  std::uint64_t telemetry_lines = 0;  ///< Telemetry lines sent.
  std::uint64_t bytes_sent = 0;
  std::uint64_t bytes_dropped = 0;  ///< Output the link did not take within the send timeout.
  std::uint64_t aborts = 0;         ///< Ctrl-C received (whether or not a command ran).
  std::uint64_t aborted_bytes = 0;  ///< Input received ahead of a Ctrl-C and discarded.
};

/// The console over one link: reads lines, runs the named command and sends its reply. Built-in
/// commands: `help` (every command's usage and summary) and `quit` (ends serve()). One thread:
/// a command that runs long (a visit) calls poll_while_busy() as it goes, so that the operator
/// can stop it (Ctrl-C) or ask where it is (Ctrl-T) meanwhile, and lines that arrive wait in a
/// fixed input buffer to run after it.
class Console {
 public:
  /// How long send() waits for a congested link before dropping the rest of a text.
  static constexpr std::uint64_t kSendTimeoutNs = 2'000'000'000;
  /// Input received and not yet run (lines typed ahead); beyond it the link holds the rest.
  static constexpr std::size_t kInputCapacity = 4096;
  /// How often poll_while_busy() reads the link (the first call of a command reads at once).
  static constexpr std::uint64_t kBusyPollNs = 5'000'000;

  Console(hal::ConsoleLink& link, hal::Clock& clock, std::vector<ConsoleCommand> commands);

  /// Runs one received line: a refused line or an unknown command gets an `err` naming the line;
  /// a command with the wrong number of arguments gets its usage. Sends the reply.
  void handle(const LineReader::Line& line);
  /// Sends `text` (lines ended by CR LF) and flushes the link, waiting up to kSendTimeoutNs
  /// while it is congested; what it does not take by then is dropped and counted.
  /// False when the link failed (closed or an I/O error).
  bool send(std::string_view text);
  /// Sends one telemetry line, `tlm <text>`.
  bool telemetry(std::string_view text);

  /// The text of the `tlm progress ...` line that answers Ctrl-T (without `tlm `), asked for at
  /// once, also while a command runs: it must not allocate (the caller formats into its own
  /// fixed buffer). Without one, Ctrl-T answers `tlm progress`.
  void set_progress_text(std::function<std::string_view()> text) {
    progress_text_ = std::move(text);
  }

  /// For a command that runs long, as it goes: at most every kBusyPollNs reads what the link
  /// holds into the input buffer and acts on its real-time bytes (Ctrl-T answers at once;
  /// Ctrl-C requests the abort and discards the input received before it). Returns false once
  /// an abort was requested for the running command. Allocates nothing. A link that closes or
  /// fails meanwhile does not abort the command.
  bool poll_while_busy();
  /// Ctrl-C arrived while the current command ran.
  [[nodiscard]] bool abort_requested() const noexcept { return abort_requested_; }

  /// Serves the link until `quit`, or the link closes (exit 0), or it fails (exit 1): waits up
  /// to `poll_ns` for input each round, runs the lines received, then calls `idle` (periodic
  /// telemetry), which may return false to end the session (exit 0).
  int serve(std::uint64_t poll_ns, const std::function<bool()>& idle);

  [[nodiscard]] const ConsoleCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] bool quit_requested() const noexcept { return quit_; }
  [[nodiscard]] const std::vector<ConsoleCommand>& commands() const noexcept { return commands_; }

 private:
  void run_command(std::string_view text, std::uint64_t line_number);
  /// Reads what the link holds into the free input space, waiting up to `wait_ns` for it.
  void read_link(std::uint64_t wait_ns);
  /// Runs the input received (lines and real-time bytes) in order, until it is empty or quit.
  void run_input();
  void send_progress();
  /// While busy: acts on the real-time bytes in the input and removes them from it.
  void take_real_time_bytes();

  hal::ConsoleLink& link_;
  hal::Clock& clock_;
  std::vector<ConsoleCommand> commands_;
  LineReader reader_;
  ConsoleReply reply_;
  ConsoleCounters counters_;
  std::string telemetry_;
  std::function<std::string_view()> progress_text_;
  std::array<std::byte, kInputCapacity> input_{};
  std::size_t input_begin_ = 0;  ///< The next byte to run.
  std::size_t input_end_ = 0;
  bool busy_ = false;  ///< A command is running.
  bool abort_requested_ = false;
  std::uint64_t busy_read_ns_ = 0;  ///< When poll_while_busy() last read the link (0: not yet).
  bool quit_ = false;
  bool link_failed_ = false;
  bool link_closed_ = false;
};

}  // namespace marvel::firmware
