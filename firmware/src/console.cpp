// The operator console (see console.hpp).
#include "console.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <utility>

namespace marvel::firmware {

namespace {

constexpr std::size_t kMaxWords = 8;  ///< The command name and up to 7 arguments.
constexpr std::size_t kReplyReserve = 16 * 1024;

}  // namespace

void LineReader::take(unsigned char c) noexcept {
  if (c == 0x08 || c == 0x7f) {  // backspace, DEL: the terminal's erase
    if (length_ > 0) --length_;
    if (columns_ > 0) --columns_;
    return;
  }
  if (c == '\t') c = ' ';
  ++columns_;
  longest_ = std::max(longest_, columns_);
  if ((c < 0x20 || c > 0x7e) && bad_byte_ < 0) {
    bad_byte_ = c;
    bad_column_ = columns_;
  }
  if (length_ < text_.size()) text_[length_++] = static_cast<char>(c);
}

void LineReader::discard() noexcept {
  length_ = 0;
  columns_ = 0;
  longest_ = 0;
  bad_byte_ = -1;
  bad_column_ = 0;
  after_cr_ = false;
}

LineReader::Line LineReader::end_line() noexcept {
  Line line;
  line.number = ++lines_;
  if (bad_byte_ >= 0) {
    const int n =
        std::snprintf(refusal_.data(), refusal_.size(),
                      "line %llu: byte 0x%02x at column %zu is not printable ASCII",
                      static_cast<unsigned long long>(line.number), bad_byte_, bad_column_);
    line.refusal = std::string_view(refusal_.data(), static_cast<std::size_t>(std::max(n, 0)));
  } else if (longest_ > kMaxLineLength) {
    const int n = std::snprintf(
        refusal_.data(), refusal_.size(), "line %llu: %zu characters, longer than %zu",
        static_cast<unsigned long long>(line.number), longest_, kMaxLineLength);
    line.refusal = std::string_view(refusal_.data(), static_cast<std::size_t>(std::max(n, 0)));
  } else {
    line.text = std::string_view(text_.data(), length_);
  }
  const bool after_cr = after_cr_;
  discard();
  after_cr_ = after_cr;
  return line;
}

ConsoleReply::ConsoleReply() { text_.reserve(kReplyReserve); }

void ConsoleReply::append(std::string_view prefix, std::string_view text) {
  text_ += prefix;
  text_ += text;
  text_ += "\r\n";
}

void ConsoleReply::line(std::string_view text) {
  if (!finished_) append("  ", text);
}

void ConsoleReply::ok(std::string_view text) {
  if (finished_) return;
  append(text.empty() ? "ok" : "ok ", text);
  finished_ = true;
}

void ConsoleReply::error(std::string_view text) {
  if (finished_) return;
  append("err ", text);
  finished_ = true;
  failed_ = true;
}

void ConsoleReply::clear() noexcept {
  text_.clear();
  finished_ = false;
  failed_ = false;
}

Console::Console(hal::ConsoleLink& link, hal::Clock& clock, std::vector<ConsoleCommand> commands)
    : link_(link), clock_(clock), commands_(std::move(commands)) {
  telemetry_.reserve(1024);
}

void Console::handle(const LineReader::Line& line) {
  ++counters_.lines;
  reply_.clear();
  busy_ = true;
  abort_requested_ = false;
  busy_read_ns_ = 0;
  if (!line.refusal.empty()) {
    reply_.error(std::string(line.refusal) + "; the line is ignored");
  } else {
    run_command(line.text, line.number);
  }
  busy_ = false;
  abort_requested_ = false;
  if (reply_.failed()) ++counters_.errors;
  if (!reply_.text().empty()) send(reply_.text());
}

void Console::run_command(std::string_view text, std::uint64_t line_number) {
  std::array<std::string_view, kMaxWords> words{};
  std::size_t count = 0;
  std::size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && text[i] == ' ') ++i;
    if (i == text.size()) break;
    const std::size_t start = i;
    while (i < text.size() && text[i] != ' ') ++i;
    if (count == words.size()) {
      reply_.error("line " + std::to_string(line_number) + ": more than " +
                   std::to_string(kMaxWords) + " words");
      return;
    }
    words[count++] = text.substr(start, i - start);
  }
  if (count == 0) return;  // an empty line: no reply, as a shell prompt
  const std::string_view name = words[0];
  const std::span<const std::string_view> args(words.data() + 1, count - 1);
  ++counters_.commands;
  if (name == "help") {
    for (const ConsoleCommand& c : commands_) {
      std::string l(c.usage);
      l.resize(std::max<std::size_t>(l.size() + 2, 24), ' ');
      reply_.line(l + std::string(c.summary));
    }
    reply_.line("help                    this list");
    reply_.line("quit                    end the console session");
    reply_.ok(std::to_string(commands_.size() + 2) + " commands");
    return;
  }
  if (name == "quit") {
    quit_ = true;
    reply_.ok("bye");
    return;
  }
  const auto it = std::find_if(commands_.begin(), commands_.end(),
                               [&](const ConsoleCommand& c) { return c.name == name; });
  if (it == commands_.end()) {
    reply_.error("line " + std::to_string(line_number) + ": unknown command \"" +
                 std::string(name) + "\" (help lists the commands)");
    return;
  }
  if (args.size() < it->min_args || args.size() > it->max_args) {
    reply_.error(std::string(name) + ": " + std::to_string(args.size()) +
                 (args.size() == 1 ? " argument" : " arguments") +
                 "; usage: " + std::string(it->usage));
    return;
  }
  it->run(args, reply_);
  if (!reply_.finished()) reply_.ok();
}

bool Console::send(std::string_view text) {
  if (link_failed_) return false;
  const auto bytes = std::as_bytes(std::span(text.data(), text.size()));
  std::size_t sent = 0;
  const std::uint64_t deadline = clock_.now_ns() + kSendTimeoutNs;
  while (sent < bytes.size()) {
    const auto n = link_.write(bytes.subspan(sent));
    if (!n) {
      link_failed_ = true;
      return false;
    }
    sent += *n;
    if (*n > 0) continue;
    const std::uint64_t now = clock_.now_ns();
    if (now >= deadline) break;
    // Congested: let the link move what it holds (a CAN transport serves its protocol).
    const auto flushed = link_.flush(std::min<std::uint64_t>(deadline - now, 10'000'000));
    if (!flushed) {
      link_failed_ = true;
      return false;
    }
    // A descriptor that is full (a pipe nobody reads yet) has nothing to serve: wait a little.
    if (*flushed) clock_.sleep_until_ns(std::min(deadline, clock_.now_ns() + 1'000'000));
  }
  counters_.bytes_sent += sent;
  counters_.bytes_dropped += bytes.size() - sent;
  const std::uint64_t now = clock_.now_ns();
  const auto flushed = link_.flush(now < deadline ? deadline - now : 0);
  if (!flushed) {
    link_failed_ = true;
    return false;
  }
  return sent == bytes.size();
}

bool Console::telemetry(std::string_view text) {
  telemetry_.clear();
  telemetry_ += "tlm ";
  telemetry_ += text;
  telemetry_ += "\r\n";
  ++counters_.telemetry_lines;
  return send(telemetry_);
}

void Console::read_link(std::uint64_t wait_ns) {
  if (link_failed_ || link_closed_) return;
  if (input_begin_ > 0) {  // room at the end for what arrives
    std::memmove(input_.data(), input_.data() + input_begin_, input_end_ - input_begin_);
    input_end_ -= input_begin_;
    input_begin_ = 0;
  }
  if (input_end_ == input_.size()) return;  // full: the link keeps the rest
  const auto stopped = [&](hal::Error e) {
    (e == hal::Error::closed ? link_closed_ : link_failed_) = true;
  };
  const auto readable = link_.wait_readable(wait_ns);
  if (!readable) return stopped(readable.error());
  if (!*readable) return;
  const auto n = link_.read(std::span(input_.data() + input_end_, input_.size() - input_end_));
  if (!n) return stopped(n.error());
  input_end_ += *n;
}

void Console::send_progress() {
  (void)telemetry(progress_text_ ? progress_text_() : std::string_view("progress"));
}

void Console::take_real_time_bytes() {
  std::size_t i = input_begin_;
  while (i < input_end_) {
    const auto c = static_cast<unsigned char>(input_[i]);
    if (c == kProgressByte) {
      std::memmove(input_.data() + i, input_.data() + i + 1, input_end_ - i - 1);
      --input_end_;
      send_progress();
    } else if (c == kAbortByte) {
      // What was typed ahead of the abort is not run.
      ++counters_.aborts;
      counters_.aborted_bytes += i - input_begin_;
      abort_requested_ = true;
      input_begin_ = i + 1;
      i = input_begin_;
    } else {
      ++i;
    }
  }
}

bool Console::poll_while_busy() {
  const std::uint64_t now = clock_.now_ns();
  if (busy_read_ns_ != 0 && now - busy_read_ns_ < kBusyPollNs) return !abort_requested_;
  busy_read_ns_ = std::max<std::uint64_t>(now, 1);
  read_link(0);
  take_real_time_bytes();
  return !abort_requested_;
}

void Console::run_input() {
  while (input_begin_ < input_end_ && !quit_) {
    const std::byte b = input_[input_begin_++];
    const auto c = static_cast<unsigned char>(b);
    if (c == kAbortByte) {  // nothing runs: the abort only discards the line typed so far
      ++counters_.aborts;
      reader_.discard();
    } else if (c == kProgressByte) {
      send_progress();
    } else {
      // A CR LF goes in whole, so that the command its CR ends does not see its LF as input.
      std::array<std::byte, 2> bytes{b, std::byte{}};
      std::size_t n = 1;
      if (c == '\r' && input_begin_ < input_end_ && input_[input_begin_] == std::byte{'\n'}) {
        bytes[n++] = input_[input_begin_++];
      }
      reader_.feed(std::span<const std::byte>(bytes.data(), n), [&](const LineReader::Line& line) {
        if (!quit_) handle(line);
      });
    }
  }
  if (input_begin_ == input_end_) input_begin_ = input_end_ = 0;
}

int Console::serve(std::uint64_t poll_ns, const std::function<bool()>& idle) {
  while (!quit_ && !link_failed_) {
    if (link_closed_ && input_begin_ == input_end_) return 0;
    read_link(input_begin_ < input_end_ ? 0 : poll_ns);
    run_input();
    if (!quit_ && idle && !idle()) break;
  }
  return link_failed_ ? 1 : 0;
}

}  // namespace marvel::firmware
