// marvel-render's work: which visits to render where, their seeds, and one visit as a sequence.
#pragma once

#include <cstdint>
#include <expected>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "marvel/hal/odometry.hpp"
#include "marvel/sim/sequence/sequence.hpp"
#include "marvel/sim/sequence/sequence_writer.hpp"
#include "marvel/sim/world/acquisition.hpp"
#include "marvel/sim/world/scene.hpp"

namespace marvel::tools::render {

namespace world = ::marvel::sim::world;

/// Exit codes of marvel-render.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;  ///< Output problems: existing sequence, unwritable dir.
inline constexpr int kExitInput = 2;    ///< Input problems: bad options, bad scene file.

/// A failure of the tool: the one-line message to print and the exit code.
struct ToolError {
  int exit_code = kExitFailure;
  std::string message;
};

template <class T>
using ToolResult = std::expected<T, ToolError>;

/// Which rig the views are rendered with.
enum class RigChoice : std::uint8_t {
  thesis,  ///< world::thesis_rig(): 288 x 227, rendered 2x2 oversampled (Section 2.3.2).
  vga,     ///< world::vga_rig(): 640 x 480, the same field of view.
};

/// Settings shared by every visit of a run.
struct RenderSettings {
  world::AcquisitionMode mode = world::AcquisitionMode::turntable;
  std::uint64_t seed = 1;
  RigChoice rig = RigChoice::thesis;
  sim::SequenceImageFormat format = sim::SequenceImageFormat::png;
  bool truth = true;  ///< Write disparity and depth maps (poses and angles are always written).
};

/// One visit to render into one sequence directory.
struct VisitJob {
  std::shared_ptr<const world::Scene> scene;
  int visit = 1;  ///< 1-based.
  std::filesystem::path out;
};

/// The seed of one visit, from the run's seed, the scene id and the visit number: the same
/// visit gets the same seed whichever subcommand renders it and in which order.
[[nodiscard]] std::uint64_t visit_seed(std::uint64_t seed, std::string_view scene_id, int visit);

/// Loads a scene file; a bad one is an input error carrying SceneError::describe().
[[nodiscard]] ToolResult<std::shared_ptr<const world::Scene>> load_scene_file(
    const std::filesystem::path& path);

/// Whether a scene is a room of the thesis' data sets (Section 8.1): it has visits and every
/// visit carries its acquisition date. The corridor's poses are undated, so it is not one.
[[nodiscard]] bool is_data_set_room(const world::Scene& scene);

/// The directory name of visit `visit`: "visit-01".
[[nodiscard]] std::string visit_directory_name(int visit);

/// Visit `visit` of `scene` into `out` itself. Input error if the scene has no such visit.
[[nodiscard]] ToolResult<std::vector<VisitJob>> visit_jobs(
    const std::shared_ptr<const world::Scene>& scene, int visit, const std::filesystem::path& out);
/// Every visit of `scene` into out/visit-NN. Input error if the scene has no visits.
[[nodiscard]] ToolResult<std::vector<VisitJob>> room_jobs(
    const std::shared_ptr<const world::Scene>& scene, const std::filesystem::path& out);

/// The tour: every data-set room among the *.toml files of `scenes_dir` (in file name order),
/// every visit into out/<scene id>/visit-NN. Scenes that are not data-set rooms are named in
/// `skipped` (file and reason). Input errors: no such directory, a bad scene file, no rooms.
[[nodiscard]] ToolResult<std::vector<VisitJob>> tour_jobs(const std::filesystem::path& scenes_dir,
                                                          const std::filesystem::path& out,
                                                          std::vector<std::string>* skipped);

/// Makes sure no job would overwrite an existing sequence: without `force` a target directory
/// holding a manifest is an error naming it; with `force` the files of an earlier sequence there
/// (sequence.toml, sequence.toml.tmp, view-NNN-*.png/pgm/pfm) are removed and nothing else.
[[nodiscard]] ToolResult<void> prepare_targets(const std::vector<VisitJob>& jobs, bool force);

/// The rig pose of the sequence format (origin below the left focal point, metres, theta from
/// the room x axis to the rig x axis, which is the optical axis turned 90 deg clockwise).
[[nodiscard]] hal::Pose2 to_rig_pose(const world::Pose& pose);

/// Renders `job` and writes it as one sequence (images, per-view true pose and angle, optional
/// disparity and depth maps, the visit's true pose and room). `on_view` runs after each view is
/// written. Returns the sequence as read back by the writer.
[[nodiscard]] ToolResult<sim::Sequence> render_job(const VisitJob& job,
                                                   const RenderSettings& settings,
                                                   const std::function<void()>& on_view = {});

class Progress;

/// What a run did.
struct RunStats {
  int visits = 0;
  int views = 0;
};

/// Renders `jobs` on `threads` worker threads (one visit per thread at a time; clamped to
/// 1..jobs). Output does not depend on `threads`. After the first failure no new visit starts;
/// the error of the failed job earliest in `jobs` is returned. `progress` may be null.
[[nodiscard]] ToolResult<RunStats> run_jobs(const std::vector<VisitJob>& jobs,
                                            const RenderSettings& settings, int threads,
                                            Progress* progress);

/// Views per visit of a mode (8 turntable, 18 robot turning).
[[nodiscard]] int views_per_visit(world::AcquisitionMode mode);

/// Bytes of all regular files under `dir` (0 if it does not exist).
[[nodiscard]] std::uintmax_t directory_bytes(const std::filesystem::path& dir);

}  // namespace marvel::tools::render
