// marvel-render's progress report: bar and per-visit lines, formatted and written under a lock.
#include "marvel/tools/render/progress.hpp"

#include <algorithm>
#include <cmath>

namespace marvel::tools::render {

std::string format_duration(double seconds) {
  const auto total =
      std::isfinite(seconds) && seconds > 0 ? static_cast<long long>(std::floor(seconds)) : 0LL;
  const long long h = total / 3600;
  const long long m = (total / 60) % 60;
  const long long s = total % 60;
  char buf[48];
  if (h > 0) {
    std::snprintf(buf, sizeof buf, "%lld:%02lld:%02lld", h, m, s);
  } else {
    std::snprintf(buf, sizeof buf, "%lld:%02lld", m, s);
  }
  return buf;
}

double eta_seconds(const ProgressSnapshot& s) {
  if (s.views_done <= 0 || s.views_total <= 0) return -1.0;
  const int left = std::max(0, s.views_total - s.views_done);
  return s.elapsed_s * static_cast<double>(left) / static_cast<double>(s.views_done);
}

namespace {

std::string eta_text(const ProgressSnapshot& s) {
  const double eta = eta_seconds(s);
  return eta < 0 ? std::string("--:--") : format_duration(eta);
}

}  // namespace

std::string format_progress_bar(const ProgressSnapshot& s, int bar_width) {
  bar_width = std::max(1, bar_width);
  const double fraction =
      s.views_total > 0 ? std::clamp(static_cast<double>(s.views_done) / s.views_total, 0.0, 1.0)
                        : 0.0;
  const auto filled = static_cast<int>(std::floor(fraction * bar_width));
  std::string line = "[";
  line.append(static_cast<std::size_t>(filled), '#');
  line.append(static_cast<std::size_t>(bar_width - filled), '-');
  line += "] ";
  line += std::to_string(s.visits_done);
  line += '/';
  line += std::to_string(s.visits_total);
  line += " visits  ";
  line += std::to_string(s.views_done);
  line += '/';
  line += std::to_string(s.views_total);
  line += " views  ";
  line += format_duration(s.elapsed_s);
  line += " elapsed  ETA ";
  line += eta_text(s);
  return line;
}

std::string format_visit_line(const ProgressSnapshot& s, std::string_view label,
                              const std::filesystem::path& out, int views) {
  std::string line = "[";
  line += std::to_string(s.visits_done);
  line += '/';
  line += std::to_string(s.visits_total);
  line += "] ";
  line += label;
  line += " -> ";
  line += out.string();
  line += " (";
  line += std::to_string(views);
  line += " views; ";
  line += format_duration(s.elapsed_s);
  line += " elapsed, ETA ";
  line += eta_text(s);
  line += ')';
  return line;
}

Progress::Progress(int visits_total, int views_total, std::FILE* stream, bool tty)
    : stream_(stream), tty_(tty), start_(std::chrono::steady_clock::now()), last_draw_(start_) {
  counts_.visits_total = visits_total;
  counts_.views_total = views_total;
  if (tty_ && stream_ != nullptr) draw_locked();
}

ProgressSnapshot Progress::snapshot_locked() const {
  ProgressSnapshot s = counts_;
  s.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  return s;
}

ProgressSnapshot Progress::snapshot() const {
  const std::lock_guard lock(mutex_);
  return snapshot_locked();
}

void Progress::draw_locked() {
  // Carriage return, the line, then erase whatever an earlier longer line left.
  std::fprintf(stream_, "\r%s\x1b[K", format_progress_bar(snapshot_locked()).c_str());
  std::fflush(stream_);
  last_draw_ = std::chrono::steady_clock::now();
}

void Progress::view_done() {
  const std::lock_guard lock(mutex_);
  ++counts_.views_done;
  if (!tty_ || stream_ == nullptr || finished_) return;
  if (std::chrono::steady_clock::now() - last_draw_ >= std::chrono::milliseconds(100)) {
    draw_locked();
  }
}

void Progress::visit_done(std::string_view label, const std::filesystem::path& out, int views) {
  const std::lock_guard lock(mutex_);
  ++counts_.visits_done;
  if (stream_ == nullptr || finished_) return;
  if (tty_) {
    draw_locked();
  } else {
    std::fprintf(stream_, "%s\n", format_visit_line(snapshot_locked(), label, out, views).c_str());
    std::fflush(stream_);
  }
}

void Progress::finish() {
  const std::lock_guard lock(mutex_);
  if (finished_) return;
  finished_ = true;
  if (tty_ && stream_ != nullptr) {
    draw_locked();
    std::fputc('\n', stream_);
    std::fflush(stream_);
  }
}

}  // namespace marvel::tools::render
