// The host simulator's main job: the mission over every visit of a recorded tour, replayed.
#pragma once

#include <cstdint>
#include <expected>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <ostream>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "marvel/boards/board_config.hpp"
#include "marvel/core/perf.hpp"
#include "marvel/drivers/service_notifier.hpp"
#include "mission.hpp"
#include "model_store.hpp"

namespace marvel::firmware {

/// One recorded visit of a tour directory.
struct TourVisit {
  std::filesystem::path directory;
  std::string label;  ///< Path relative to the tour, e.g. "914/visit-04".
  std::string group;  ///< First component ("914"): the place as the recording named it.
  int index = 0;      ///< Trailing number of the last component (4), 0 if none.
};

/// Every sequence (a directory with a sequence.toml) under `tour`, at most two levels deep, in
/// the order a robot touring the rooms takes them: visit number first, then the group name (so
/// 913/visit-01, 914/visit-01, ..., 913/visit-02, ...). A tour that is itself one sequence
/// gives one visit. Error text when the directory does not exist or holds no sequence.
[[nodiscard]] std::expected<std::vector<TourVisit>, std::string> list_tour(
    const std::filesystem::path& tour);

struct TourOptions {
  std::filesystem::path tour;  ///< Empty: the board's [devices.sequence] directory.
  std::optional<std::size_t> max_visits;
  bool fresh = false;  ///< Start from an empty database (the saved one is replaced).
  /// The service manager (systemd), told when the job is ready, each visit's line, and kept
  /// alive between visits. Null: nobody to tell.
  drivers::ServiceNotifier* service = nullptr;
};

/// The lines the firmware prints for a visit: the decision line (place, pose, recognition
/// figures, sizes, then `truth_note`), the stage times, the turn line of a robot turning in
/// place (with the headings' largest error against `true_angles` when there is one per view),
/// and a warning. Appends them to `lines`; returns false when the visit failed or warned.
bool append_visit_lines(const VisitReport& report, std::string_view truth_note,
                        std::span<const double> true_angles, std::vector<std::string>& lines);

/// What a job of the firmware runs on: the mission on the board's core arena, with its model
/// store and stage counters (set up by with_mission).
struct MissionContext {
  Mission& mission;
  ModelStore& store;
  core::PerfCounters& perf;
};

/// Sets up what every mission job needs: the board's file storage (created if missing), the
/// model store, the stage counters with the board's budgets, and a Mission on the core arena of
/// the board's capacity profile; loads the saved database unless `fresh`, printing a `models:`
/// line; then runs `job` and returns its exit code. Returns 1 when the saved database cannot be
/// loaded (it is kept), 2 when the board cannot run missions (error text on `err`).
int with_mission(const boards::BoardConfig& board, bool fresh, std::ostream& out, std::ostream& err,
                 const std::function<int(MissionContext&)>& job);

/// A recorded tour: its directory and its visits in the order they are played.
struct BoardTour {
  std::filesystem::path directory;
  std::vector<TourVisit> visits;
};

/// The visits of a recorded tour played one at a time through the replay devices, with the
/// truth bookkeeping of the recordings (which room each place was made in). The main job plays
/// them all; the console plays them on command.
class TourPlayer {
 public:
  TourPlayer(const boards::BoardConfig& board, BoardTour tour)
      : board_(board), directory_(std::move(tour.directory)), visits_(std::move(tour.visits)) {}

  /// What one visit printed and decided.
  struct Played {
    std::vector<std::string> lines;  ///< The visit line, its times, its turn line, a warning.
    VisitReport report;
    bool ok = false;  ///< Ran without a failure or warning.
    /// The recording could not be read or replayed: the mission did not run, `lines` is empty
    /// and report.error says why.
    bool recording_error = false;
  };
  /// Plays the next visit on `mission`. Requires !done(). A visit the mission's progress check
  /// aborted was not made: it stays the next one, and is not counted.
  [[nodiscard]] Played play_next(Mission& mission);

  [[nodiscard]] bool done() const noexcept { return next_ >= visits_.size(); }
  [[nodiscard]] std::size_t next() const noexcept { return next_; }
  [[nodiscard]] const std::vector<TourVisit>& visits() const noexcept { return visits_; }
  [[nodiscard]] const std::filesystem::path& directory() const noexcept { return directory_; }
  /// Decisions so far by name (`recognised`, `new`, ...).
  [[nodiscard]] const std::map<std::string, std::size_t>& decisions() const noexcept {
    return decisions_;
  }
  /// Recognitions judged against the recordings' truth, and how many named the right room.
  [[nodiscard]] std::size_t judged() const noexcept { return judged_; }
  [[nodiscard]] std::size_t correct() const noexcept { return correct_; }
  [[nodiscard]] std::size_t failures() const noexcept { return failures_; }

 private:
  struct PlaceTruth {
    std::string room;
    std::optional<hal::Pose2> pose;  ///< Of the visit that created the place.
  };
  const boards::BoardConfig& board_;
  std::filesystem::path directory_;
  std::vector<TourVisit> visits_;
  std::size_t next_ = 0;
  std::map<std::uint32_t, PlaceTruth> truth_of_place_;
  std::map<std::string, std::size_t> decisions_;
  std::size_t judged_ = 0, correct_ = 0, failures_ = 0;
};

/// The tour a board replays: `tour` when given, else the board's [devices.sequence] directory,
/// listed (and cut to `max_visits`). Error text says what is missing and how to render it.
[[nodiscard]] std::expected<BoardTour, std::string> board_tour(
    const boards::BoardConfig& board, const std::filesystem::path& tour,
    std::optional<std::size_t> max_visits);

/// Runs the mission over the tour with the board's replay devices and its storage, printing one
/// line per visit (decision, place, pose, truth check when the recording has ground truth, stage
/// times) and a summary. Returns the process exit code: 0 when every visit ran (whatever it
/// decided), 1 when a visit failed or the database could not be saved, 2 for a board that cannot
/// run the tour.
int run_tour(const boards::BoardConfig& board, const TourOptions& options, std::ostream& out,
             std::ostream& err);

}  // namespace marvel::firmware
