// Benchmark: seconds to render one 8-view turntable visit at 288 x 227 (goal: <= 1 s, one core).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>

#include "marvel/sim/world/acquisition.hpp"
#include "marvel/sim/world/render.hpp"
#include "marvel/sim/world/scene.hpp"

namespace world = marvel::sim::world;

int main(int argc, char** argv) {
  int runs = 3;
  std::string scene_path;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--runs" && i + 1 < argc) {
      runs = std::atoi(argv[++i]);
    } else {
      scene_path = a;
    }
  }
  if (scene_path.empty() || runs < 1) {
    std::fprintf(stderr, "usage: bench_render [--runs N] SCENE.toml\n");
    return 2;
  }
  auto scene = world::load_scene(scene_path);
  if (!scene) {
    std::fprintf(stderr, "%s\n", scene.error().describe().c_str());
    return 1;
  }
  auto state = world::scene_for_visit(*scene, 1);
  if (!state) {
    std::fprintf(stderr, "%s\n", state.error().describe().c_str());
    return 1;
  }
  const auto plan = world::acquisition_plan(world::AcquisitionMode::turntable, 8, 7);
  double best = 1e30, total = 0, best_cpu = 1e30;
  std::size_t checksum = 0;
  for (int r = 0; r < runs; ++r) {
    const std::clock_t c0 = std::clock();
    const auto t0 = std::chrono::steady_clock::now();
    auto views = world::render_visit(*state, world::thesis_rig(), world::RenderOptions{}, plan,
                                     static_cast<std::uint64_t>(r));
    const auto t1 = std::chrono::steady_clock::now();
    const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    best_cpu = std::min(best_cpu, cpu);
    if (!views || views->size() != 8) {
      std::fprintf(stderr, "render failed\n");
      return 1;
    }
    for (const auto& v : *views) checksum += v.left(10, 10) + v.right(100, 100);
    const double s = std::chrono::duration<double>(t1 - t0).count();
    best = std::min(best, s);
    total += s;
  }
  // The goal is stated for one core: the ratio uses CPU time (wall time suffers on a loaded
  // machine); the renderer is single-threaded.
  std::printf(
      "render_visit: 8 views at 288x227 (oversample 2), %d run(s): CPU %.3f s per visit (best), "
      "wall %.3f s best / %.3f s mean; ratio to the 1 s goal: %.2f (checksum %zu)\n",
      runs, best_cpu, best, total / runs, best_cpu / 1.0, checksum);
  return 0;
}
