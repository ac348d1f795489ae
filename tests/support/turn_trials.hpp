// Rendered robot-turning trials of the shipped scenes (2.3.5): one set of seeds for every test
// that measures the view-to-view rotation, so their sequences are the same.
#pragma once

#include <algorithm>
#include <cstdint>
#include <expected>
#include <string>
#include <utility>
#include <vector>

#include "marvel/sim/world/acquisition.hpp"
#include "marvel/sim/world/render.hpp"
#include "marvel/sim/world/scene.hpp"

namespace marvel::test {

/// One trial: the plan (true and odometry headings of the 18 views) and the rendered views.
struct TurnTrial {
  sim::world::AcquisitionPlan plan;
  std::vector<sim::world::RenderedView> views;
};

/// Trial `trial` (from 1) of `room` (sim/scenes/<room>.toml under `source_dir`), the robot
/// turning in place through 18 views with the thesis rig. Trial k is the scene's visit k; a
/// scene with fewer visits is seen from its last visit's pose turned by 10 deg per extra
/// trial. The plan and noise seeds are the pipeline test's, so trial 1 gives its sequences.
/// Errors: a message naming the scene and what failed.
inline std::expected<TurnTrial, std::string> render_turn_trial(const std::string& source_dir,
                                                               const std::string& room, int trial) {
  constexpr double kPi = 3.14159265358979323846;
  const std::string path = source_dir + "/sim/scenes/" + room + ".toml";
  const auto scene = sim::world::load_scene(path);
  if (!scene) return std::unexpected(scene.error().describe());
  const int visits = static_cast<int>(scene->visits.size());
  auto state = sim::world::scene_for_visit(*scene, std::min(trial, visits));
  if (!state) return std::unexpected(path + ": " + state.error().describe());
  if (trial > visits) state->pose.heading_rad += 10.0 * (trial - visits) * (kPi / 180.0);
  std::uint64_t seed = 1000u + 37u * static_cast<std::uint64_t>(trial);
  for (const char c : room) seed = seed * 131u + static_cast<unsigned char>(c);
  TurnTrial t;
  t.plan = sim::world::acquisition_plan(sim::world::AcquisitionMode::robot_turn, 18, seed);
  auto rendered = sim::world::render_visit(*state, sim::world::thesis_rig(),
                                           sim::world::RenderOptions{}, t.plan, seed + 1);
  if (!rendered) return std::unexpected(path + ": " + rendered.error().message);
  t.views = std::move(*rendered);
  return t;
}

}  // namespace marvel::test
