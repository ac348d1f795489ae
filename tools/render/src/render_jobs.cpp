// marvel-render's work: job lists, seeds, target checks, one visit as a sequence, the thread pool.
#include "marvel/tools/render/render_jobs.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <limits>
#include <mutex>
#include <numbers>
#include <optional>
#include <system_error>
#include <thread>
#include <utility>

#include "marvel/imageio/image.hpp"
#include "marvel/sim/sequence/sequence_error.hpp"
#include "marvel/sim/world/random.hpp"
#include "marvel/sim/world/render.hpp"
#include "marvel/tools/render/progress.hpp"

#ifndef MARVEL_RENDER_VERSION
#define MARVEL_RENDER_VERSION "0"
#endif

namespace marvel::tools::render {
namespace {

namespace fs = std::filesystem;

constexpr double kMetresPerFoot = 0.3048;
/// Recording clock of a rendered visit: view k is taken at 1 s + k * 2 s (a 45 deg turn at the
/// replay's default 45 deg/s plus settling); both cameras are triggered together.
constexpr std::uint64_t kFirstViewNs = 1'000'000'000;
constexpr std::uint64_t kViewPeriodNs = 2'000'000'000;

ToolError input_error(std::string message) { return {kExitInput, std::move(message)}; }
ToolError output_error(std::string message) { return {kExitFailure, std::move(message)}; }

double wrap_pi(double a) {
  const double r = std::remainder(a, 2 * std::numbers::pi);
  return r >= std::numbers::pi ? r - 2 * std::numbers::pi : r;
}

/// Commanded angles are k * step; keep them in the format's [0, 360).
double wrap_360(double deg) {
  double r = std::fmod(deg, 360.0);
  if (r < 0) r += 360.0;
  return r >= 360.0 ? 0.0 : r;
}

/// +inf where the renderer has no true disparity (non-positive or non-finite), as the format
/// requires; depth follows the same mask.
void truth_maps(const world::RenderedView& view, imageio::Image<float>& disparity,
                imageio::Image<float>& depth) {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  disparity = view.disparity_px;
  depth = view.depth_mm;
  const auto d = disparity.pixels();
  const auto z = depth.pixels();
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (!(std::isfinite(d[i]) && d[i] > 0.0F)) {
      d[i] = kInf;
      z[i] = kInf;
    } else if (!(std::isfinite(z[i]) && z[i] > 0.0F)) {
      z[i] = kInf;
    }
  }
}

std::string visit_label(const world::Scene& scene, int visit) {
  return scene.id + " visit " + std::to_string(visit);
}

/// `text` starts with `prefix`: then it is removed.
bool eat(std::string_view& text, std::string_view prefix) {
  if (!text.starts_with(prefix)) return false;
  text.remove_prefix(prefix.size());
  return true;
}

/// The writer's own file names: the files of an earlier sequence in a directory
/// ("sequence.toml", "sequence.toml.tmp", "view-NNN-(left|right)[-disparity|-depth].ext").
bool is_sequence_file(std::string_view name) {
  if (name == "sequence.toml" || name == "sequence.toml.tmp") return true;
  if (!eat(name, "view-")) return false;
  std::size_t digits = 0;
  while (digits < name.size() && name[digits] >= '0' && name[digits] <= '9') ++digits;
  if (digits < 3) return false;
  name.remove_prefix(digits);
  if (!eat(name, "-left") && !eat(name, "-right")) return false;
  if (!eat(name, "-disparity")) (void)eat(name, "-depth");
  return name == ".png" || name == ".pgm" || name == ".pfm";
}

}  // namespace

std::uint64_t visit_seed(std::uint64_t seed, std::string_view scene_id, int visit) {
  return world::mix_seed(world::mix_seed(seed, world::hash_string(scene_id)),
                         static_cast<std::uint64_t>(visit));
}

ToolResult<std::shared_ptr<const world::Scene>> load_scene_file(const fs::path& path) {
  auto scene = world::load_scene(path);
  if (!scene) return std::unexpected(input_error(scene.error().describe()));
  return std::make_shared<const world::Scene>(std::move(*scene));
}

bool is_data_set_room(const world::Scene& scene) {
  return !scene.visits.empty() &&
         std::ranges::all_of(scene.visits, [](const world::Visit& v) { return !v.date.empty(); });
}

std::string visit_directory_name(int visit) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "visit-%02d", visit);
  return buf;
}

ToolResult<std::vector<VisitJob>> visit_jobs(const std::shared_ptr<const world::Scene>& scene,
                                             int visit, const fs::path& out) {
  const int count = static_cast<int>(scene->visits.size());
  if (visit < 1 || visit > count) {
    return std::unexpected(input_error(
        scene->file + ": --visit " + std::to_string(visit) + " is out of range: the scene has " +
        (count == 0 ? std::string("no visits") : "visits 1.." + std::to_string(count))));
  }
  return std::vector<VisitJob>{VisitJob{scene, visit, out}};
}

ToolResult<std::vector<VisitJob>> room_jobs(const std::shared_ptr<const world::Scene>& scene,
                                            const fs::path& out) {
  if (scene->visits.empty()) {
    return std::unexpected(input_error(scene->file + ": the scene has no [[visit]] to render"));
  }
  std::vector<VisitJob> jobs;
  for (int v = 1; v <= static_cast<int>(scene->visits.size()); ++v) {
    jobs.push_back(VisitJob{scene, v, out / visit_directory_name(v)});
  }
  return jobs;
}

ToolResult<std::vector<VisitJob>> tour_jobs(const fs::path& scenes_dir, const fs::path& out,
                                            std::vector<std::string>* skipped) {
  std::error_code ec;
  if (!fs::is_directory(scenes_dir, ec)) {
    return std::unexpected(
        input_error(scenes_dir.string() + ": --scenes: not a directory of scene files"));
  }
  std::vector<fs::path> files;
  for (fs::directory_iterator it(scenes_dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (it->path().extension() == ".toml" && it->is_regular_file()) files.push_back(it->path());
  }
  if (ec) return std::unexpected(input_error(scenes_dir.string() + ": " + ec.message()));
  std::ranges::sort(files);
  std::vector<VisitJob> jobs;
  for (const fs::path& file : files) {
    auto scene = load_scene_file(file);
    if (!scene) return std::unexpected(scene.error());
    if (!is_data_set_room(**scene)) {
      if (skipped != nullptr) {
        skipped->push_back(
            file.string() + " (" + (*scene)->id + "): " +
            ((*scene)->visits.empty() ? "no visits" : "undated visits, not a data-set room"));
      }
      continue;
    }
    auto room = room_jobs(*scene, out / (*scene)->id);
    if (!room) return std::unexpected(room.error());
    jobs.insert(jobs.end(), room->begin(), room->end());
  }
  if (jobs.empty()) {
    return std::unexpected(input_error(
        scenes_dir.string() + ": no data-set room (a scene whose visits all have a date)"));
  }
  return jobs;
}

ToolResult<void> prepare_targets(const std::vector<VisitJob>& jobs, bool force) {
  for (const VisitJob& job : jobs) {
    std::error_code ec;
    const fs::path manifest = job.out / std::string(sim::kManifestFileName);
    const bool exists = fs::exists(manifest, ec);
    if (exists && !force) {
      return std::unexpected(output_error(
          job.out.string() + ": already holds a sequence (" + manifest.string() +
          "); not overwriting it: pass --force to replace it, or choose another --out"));
    }
    if (!force || !fs::is_directory(job.out, ec)) continue;
    for (fs::directory_iterator it(job.out, ec), end; !ec && it != end; it.increment(ec)) {
      if (!it->is_regular_file() || !is_sequence_file(it->path().filename().string())) continue;
      std::error_code rm;
      fs::remove(it->path(), rm);
      if (rm) {
        return std::unexpected(
            output_error(it->path().string() + ": cannot remove for --force: " + rm.message()));
      }
    }
    if (ec) return std::unexpected(output_error(job.out.string() + ": " + ec.message()));
  }
  return {};
}

hal::Pose2 to_rig_pose(const world::Pose& pose) {
  return hal::Pose2{.x_m = pose.position_ft.x * kMetresPerFoot,
                    .y_m = pose.position_ft.y * kMetresPerFoot,
                    .theta_rad = wrap_pi(pose.heading_rad - std::numbers::pi / 2)};
}

int views_per_visit(world::AcquisitionMode mode) {
  return mode == world::AcquisitionMode::turntable ? 8 : 18;
}

ToolResult<sim::Sequence> render_job(const VisitJob& job, const RenderSettings& settings,
                                     const std::function<void()>& on_view) {
  const world::Scene& scene = *job.scene;
  const auto state = world::scene_for_visit(scene, job.visit);
  if (!state) return std::unexpected(input_error(state.error().describe()));

  const std::uint64_t seed = visit_seed(settings.seed, scene.id, job.visit);
  const world::AcquisitionPlan plan = world::acquisition_plan(
      settings.mode, views_per_visit(settings.mode), world::mix_seed(seed, 1));
  const core::StereoRig rig =
      settings.rig == RigChoice::vga ? world::vga_rig() : world::thesis_rig();
  const world::RenderOptions options{};
  const bool turntable = settings.mode == world::AcquisitionMode::turntable;
  const world::Visit& visit = scene.visits[static_cast<std::size_t>(job.visit - 1)];

  sim::SequenceHeader header;
  header.description = scene.name + ", visit " + std::to_string(job.visit) +
                       (visit.label.empty() ? std::string() : " (" + visit.label + ")") +
                       (visit.date.empty() ? std::string() : ", " + visit.date) + "; " +
                       std::to_string(plan.views.size()) + " views, " +
                       (turntable ? "turntable" : "robot turning") + ", " +
                       (settings.rig == RigChoice::vga ? "vga" : "thesis") + " rig, seed " +
                       std::to_string(settings.seed);
  header.source = std::string("marvel-render ") + MARVEL_RENDER_VERSION;
  header.mode = turntable ? sim::AcquisitionMode::turntable : sim::AcquisitionMode::robot_turning;
  header.rig = rig;
  header.calibration_reference = settings.rig == RigChoice::vga
                                     ? "ideal simulated rig: marvel::sim::world::vga_rig()"
                                     : "ideal simulated rig: marvel::sim::world::thesis_rig()";
  header.visit_truth = sim::VisitTruth{.room = scene.id, .pose = to_rig_pose(state->pose)};

  auto writer = sim::SequenceWriter::create(job.out, std::move(header),
                                            {.image_format = settings.format, .durable = false});
  if (!writer) return std::unexpected(output_error(writer.error().describe()));

  imageio::Image<float> disparity;
  imageio::Image<float> depth;
  double previous_reported_deg = 0.0;
  for (std::size_t k = 0; k < plan.views.size(); ++k) {
    const world::ViewAngles& angles = plan.views[k];
    auto view = world::render_view(*state, rig, options, world::view_pose(state->pose, angles),
                                   world::mix_seed(seed, 100 + k));
    if (!view) {
      return std::unexpected(output_error(scene.file + ": " + visit_label(scene, job.visit) +
                                          ", view " + std::to_string(k) +
                                          ": render failed: " + view.error().message));
    }
    sim::SequenceView record;
    record.index = static_cast<int>(k);
    record.commanded_angle_deg = wrap_360(angles.commanded_deg);
    record.reported_angle_deg = angles.reported_deg;
    record.left_timestamp_ns = kFirstViewNs + k * kViewPeriodNs;
    record.right_timestamp_ns = record.left_timestamp_ns;
    if (!turntable) {
      // The robot turns in place about the left focal point: odometry is a pure rotation.
      const double theta = angles.reported_deg * std::numbers::pi / 180.0;
      const double step = (angles.reported_deg - previous_reported_deg) * std::numbers::pi / 180.0;
      record.odometry = sim::ViewOdometry{.timestamp_ns = record.left_timestamp_ns,
                                          .pose = {0.0, 0.0, theta},
                                          .increment = {0.0, 0.0, k == 0 ? 0.0 : step}};
      previous_reported_deg = angles.reported_deg;
    }
    record.truth.rig_pose = to_rig_pose(view->pose);
    record.truth.angle_deg = angles.true_deg;
    sim::SequenceViewImages images{.left = view->left.view(), .right = view->right.view()};
    if (settings.truth) {
      truth_maps(*view, disparity, depth);
      images.left_disparity = std::as_const(disparity).view();
      images.left_depth_mm = std::as_const(depth).view();
    }
    if (auto added = writer->add_view(std::move(record), images); !added) {
      return std::unexpected(output_error(added.error().describe()));
    }
    if (on_view) on_view();
  }
  auto sequence = writer->finish();
  if (!sequence) return std::unexpected(output_error(sequence.error().describe()));
  return std::move(*sequence);
}

ToolResult<RunStats> run_jobs(const std::vector<VisitJob>& jobs, const RenderSettings& settings,
                              int threads, Progress* progress) {
  const int count = static_cast<int>(jobs.size());
  threads = std::clamp(threads, 1, std::max(1, count));
  std::atomic<int> next{0};
  std::atomic<bool> failed{false};
  std::mutex mutex;
  std::optional<std::pair<int, ToolError>> first_error;
  RunStats stats;

  const auto worker = [&] {
    for (;;) {
      if (failed.load()) return;
      const int i = next.fetch_add(1);
      if (i >= count) return;
      const VisitJob& job = jobs[static_cast<std::size_t>(i)];
      auto done = render_job(job, settings, [&] {
        if (progress != nullptr) progress->view_done();
      });
      const std::lock_guard lock(mutex);
      if (!done) {
        failed.store(true);
        if (!first_error || i < first_error->first) first_error.emplace(i, done.error());
        return;
      }
      ++stats.visits;
      stats.views += static_cast<int>(done->views.size());
      if (progress != nullptr) {
        progress->visit_done(visit_label(*job.scene, job.visit), job.out,
                             static_cast<int>(done->views.size()));
      }
    }
  };
  {
    std::vector<std::jthread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
    worker();
  }  // joins
  if (first_error) return std::unexpected(first_error->second);
  return stats;
}

std::uintmax_t directory_bytes(const fs::path& dir) {
  std::uintmax_t total = 0;
  std::error_code ec;
  for (fs::recursive_directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    std::error_code size_ec;
    if (it->is_regular_file(size_ec)) {
      const auto size = it->file_size(size_ec);
      if (!size_ec) total += size;
    }
  }
  return total;
}

}  // namespace marvel::tools::render
