// The mission of one visit (thesis Ch. 2-7, 10): acquire the 360-degree views, build the floor
// data set, recognise it against the candidate models of the topological map, then update the
// recognised model or create a new one, and save the database.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "acquisition.hpp"
#include "marvel/boards/board_config.hpp"
#include "marvel/core/arena.hpp"
#include "marvel/core/model/update.hpp"
#include "marvel/core/perf.hpp"
#include "marvel/core/pipeline/data_set_builder.hpp"
#include "marvel/core/pipeline/place_recognition.hpp"
#include "marvel/core/recognition/database.hpp"
#include "marvel/core/recognition/workspace.hpp"
#include "marvel/hal/clock.hpp"
#include "marvel/hal/odometry.hpp"
#include "marvel/hal/stereo_camera.hpp"
#include "marvel/hal/turntable.hpp"
#include "model_store.hpp"

namespace marvel::firmware {

/// The devices a visit uses. `device_clock` paces the devices (waits for the turntable and the
/// camera); `timing_clock` measures the stage times (the same clock on a robot; on the host
/// simulator the devices run on simulated time and the stages are timed on the real clock).
struct MissionDevices {
  hal::StereoCamera& camera;
  hal::Turntable& turntable;
  hal::Odometry* odometry = nullptr;  ///< Optional.
  hal::Clock& device_clock;
  const hal::Clock& timing_clock;
};

/// What the mission decided for one visit (6.1, 10.2).
enum class Decision : std::uint8_t {
  recognised,  ///< One model passed: its weights were updated with the data (Ch. 7).
  new_place,   ///< No model passed: the data set became a new model (B.1).
  ambiguous,   ///< Several passed or nearly passed: nothing was changed; a second data set
               ///< from another position is needed (10.2).
  failed,      ///< A device or stage failed; `error` says which and why. Nothing was changed.
  aborted,     ///< Stopped by the progress check (the operator); `error` says where. Nothing
               ///< was changed.
};
[[nodiscard]] std::string_view to_string(Decision decision) noexcept;

/// Everything the mission reports about one visit.
struct VisitReport {
  std::string label;
  Decision decision = Decision::failed;
  std::string error;           ///< For failed: "<stage>: <what>"; for aborted: where it stopped.
  std::uint32_t model_id = 0;  ///< The recognised or created model.
  std::string model_name;
  /// Robot pose in the model frame (feet, radians), for recognised.
  core::recognition::Transform2 pose{};
  double data_fraction = 0.0;  ///< Recognition test figures of the chosen model.
  double model_fraction = 0.0;
  std::uint32_t candidates = 0;
  std::uint32_t passed = 0;
  std::uint32_t near_misses = 0;
  std::vector<std::uint32_t> contenders;  ///< Model ids, for ambiguous.
  std::uint32_t views = 0;
  std::uint32_t matched_edgels = 0;  ///< Over all views.
  std::uint32_t vertical_edges = 0;  ///< In the data set.
  std::uint32_t data_points = 0;
  std::uint32_t model_points = 0;  ///< Of the recognised or created model, after the update.
  std::uint32_t models = 0;        ///< In the database after the visit.
  std::uint64_t saved_bytes = 0;   ///< Database file size after the save (0: not saved).
  /// A robot turning in place (the board's acquisition mode robot-turning, thesis 2.3.5): where
  /// the view-to-view rotations came from after the loop closure (the last step is the one from
  /// the last view back to the first), the views whose left image was bare, the closure, and
  /// each view's heading from the first view as the data set was built with it.
  struct Turn {
    std::uint32_t steps = 0;
    std::uint32_t from_edges = 0;
    std::uint32_t from_profiles = 0;
    std::uint32_t from_weak_profiles = 0;
    std::uint32_t by_loop_closure = 0;
    std::uint32_t odometry = 0;  ///< Left at the odometry's rotation.
    std::uint32_t bare_views = 0;
    double residual_deg = 0.0;
    bool consistent = true;
    std::vector<double> headings_deg;
  };
  Turn turn;
  /// Time spent per stage in this visit: what the visit booked into the mission's
  /// PerfCounters (the difference of their totals), so each stage time is measured once.
  std::array<std::uint64_t, core::kStageCount> stage_ns{};
};

/// Settings of the mission, from the board (and the thesis defaults).
struct MissionConfig {
  boards::AcquisitionConfig acquisition;
  core::StereoRig rig;
  core::pipeline::DataSetParams data_set;
  core::pipeline::PlaceParams places;
  std::uint64_t home_timeout_ns = 60'000'000'000;
  std::uint64_t move_timeout_ns = 30'000'000'000;
  std::uint64_t capture_timeout_ns = 2'000'000'000;
};

/// The mission's settings for `board`. Error text names what is unusable.
[[nodiscard]] std::expected<MissionConfig, std::string> mission_config_for(
    const boards::BoardConfig& board);

/// The acquisition settings of a mission (views, timeouts).
[[nodiscard]] AcquisitionSettings acquisition_settings(const MissionConfig& config) noexcept;

/// Runs visits one after the other on the core arena of one profile. Keeps the current place
/// (for the candidate selection of Ch. 6) and records every traversal in the topological map.
/// Allocates while constructing (the stages work in the arena; the acquisition's image buffers
/// are its own) and for report strings only. The views are acquired by one Acquisition
/// (acquisition.hpp) whose per-view callback runs the matching, vertical edges and view
/// assembly of each view as it arrives.
class Mission {
 public:
  template <const core::CapacityProfile& P>
  Mission(const MissionConfig& config, core::CoreArena<P>& arena, ModelStore& store,
          core::PerfCounters& perf)
      : config_(config),
        builder_(arena, config.rig, config.data_set),
        places_(arena, config.places),
        image_fits_(arena.images.left.view(config.rig.image).has_value()),
        acquisition_(acquisition_settings(config), config.rig.image),
        store_(store),
        perf_(perf) {}

  /// Loads the saved database (none saved yet is not an error: the mission starts empty).
  /// Error text names the blob and what is wrong; the database is then left empty.
  [[nodiscard]] std::expected<core::model::DecodeSummary, std::string> load();

  /// One visit: acquisition, data set, recognition, update or new model, save.
  [[nodiscard]] VisitReport run_visit(MissionDevices& devices, const std::string& label);

  /// The check asked while later visits run (see ProgressCheck): a false answer stops the visit
  /// before its recognition, with Decision::aborted and nothing changed. Recognition, update and
  /// save, once begun, run to their end (milliseconds), so the saved database always matches
  /// the one in memory. An empty check (the default) lets every visit run.
  void set_progress_check(ProgressCheck check) noexcept { progress_ = check; }

  [[nodiscard]] const core::model::ModelDatabase& database() const noexcept {
    return places_.database();
  }
  [[nodiscard]] const core::model::TopologicalMap& map() const noexcept { return places_.map(); }
  /// The place the robot is believed to be in (the last recognised or created model).
  [[nodiscard]] std::optional<std::uint32_t> current_place() const noexcept {
    return places_.current_place();
  }
  /// Forget the current place (lost: the next visit tests every model, Ch. 6).
  void set_lost() noexcept { places_.set_current_place(std::nullopt); }
  [[nodiscard]] std::span<const core::features::DataPoint> last_data_set() const noexcept {
    return builder_.data_set();
  }

 private:
  void visit(MissionDevices& d, VisitReport& r);
  bool acquire_data_set(MissionDevices& d, VisitReport& r);
  bool decide(MissionDevices& d, VisitReport& r);
  /// Asks the progress check before `phase`; false (the visit marked aborted `where`) to stop.
  bool go_on(VisitPhase phase, std::string_view where, VisitReport& r);
  void save(MissionDevices& d, VisitReport& r);

  MissionConfig config_;
  core::pipeline::DataSetBuilder builder_;
  core::pipeline::PlaceRecogniser places_;
  bool image_fits_;  ///< The rig's image fits the capacity profile.
  Acquisition acquisition_;
  ModelStore& store_;
  core::PerfCounters& perf_;
  ProgressCheck progress_{};
};

}  // namespace marvel::firmware
