// marvel-render's progress report: a redrawn bar on a terminal, one line per visit otherwise.
#pragma once

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <string>
#include <string_view>

namespace marvel::tools::render {

/// Counts at one moment of a run.
struct ProgressSnapshot {
  int visits_done = 0;
  int visits_total = 0;
  int views_done = 0;
  int views_total = 0;
  double elapsed_s = 0.0;
};

/// "0:07", "1:05", "1:02:03" (seconds rounded down; negative and non-finite read as 0).
[[nodiscard]] std::string format_duration(double seconds);

/// Estimated seconds left, from the views done so far; negative when unknown (nothing done).
[[nodiscard]] double eta_seconds(const ProgressSnapshot& s);

/// The terminal line: "[########----------------] 12/37 visits  96/296 views  0:12 elapsed
/// ETA 0:25" with a bar of `bar_width` cells filled in proportion to the views done.
[[nodiscard]] std::string format_progress_bar(const ProgressSnapshot& s, int bar_width = 24);

/// The line of a finished visit when stderr is not a terminal:
/// "[12/37] 914 visit 3 -> out/914/visit-03 (8 views; 0:12 elapsed, ETA 0:25)".
[[nodiscard]] std::string format_visit_line(const ProgressSnapshot& s, std::string_view label,
                                            const std::filesystem::path& out, int views);

/// Thread-safe progress of a run written to `stream`. On a terminal (`tty`) the bar is redrawn
/// in place at most every 100 ms and after every visit; otherwise one line per finished visit.
class Progress {
 public:
  Progress(int visits_total, int views_total, std::FILE* stream, bool tty);

  void view_done();
  void visit_done(std::string_view label, const std::filesystem::path& out, int views);
  /// Ends the bar's line (terminal only). Idempotent.
  void finish();

  [[nodiscard]] ProgressSnapshot snapshot() const;

 private:
  [[nodiscard]] ProgressSnapshot snapshot_locked() const;
  void draw_locked();

  mutable std::mutex mutex_;
  std::FILE* stream_;
  bool tty_;
  bool finished_ = false;
  ProgressSnapshot counts_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

}  // namespace marvel::tools::render
