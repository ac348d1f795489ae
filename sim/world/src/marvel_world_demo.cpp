// Example program: renders one view of a scene visit and writes the docs pictures
// (left image, side-by-side pair, disparity, SVG plan).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include "marvel/imageio/write.hpp"
#include "marvel/sim/world/acquisition.hpp"
#include "marvel/sim/world/plan.hpp"
#include "marvel/sim/world/render.hpp"
#include "marvel/sim/world/scene.hpp"

namespace world = marvel::sim::world;
namespace imageio = marvel::imageio;

namespace {

int usage() {
  std::fprintf(stderr,
               "usage: marvel_world_demo SCENE.toml VISIT OUT_DIR [VIEW [vga]]\n"
               "  renders view VIEW (0-7, turntable plan, seed 1; -1: all, as a montage) of visit "
               "VISIT and writes\n"
               "  OUT_DIR/render-<id>-v<visit>-{left,pair,disparity}.png and\n"
               "  OUT_DIR/scene-<id>-plan.svg\n");
  return 2;
}

bool write(const std::filesystem::path& path, const imageio::Image8& image) {
  auto r = imageio::write_png(path, image.view());
  if (!r) {
    std::fprintf(stderr, "%s\n", r.error().describe().c_str());
    return false;
  }
  std::printf("wrote %s\n", path.string().c_str());
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) return usage();
  const std::filesystem::path scene_path = argv[1];
  const int visit = std::atoi(argv[2]);
  const std::filesystem::path out = argv[3];
  const int view_index = argc > 4 ? std::atoi(argv[4]) : 0;
  const bool vga = argc > 5 && std::string(argv[5]) == "vga";
  auto scene = world::load_scene(scene_path);
  if (!scene) {
    std::fprintf(stderr, "%s\n", scene.error().describe().c_str());
    return 1;
  }
  auto state = world::scene_for_visit(*scene, visit);
  if (!state) {
    std::fprintf(stderr, "%s\n", state.error().describe().c_str());
    return 1;
  }
  const auto plan = world::acquisition_plan(world::AcquisitionMode::turntable, 8, 1);
  const auto rig = vga ? world::vga_rig() : world::thesis_rig();
  std::filesystem::create_directories(out);
  if (view_index == -1) {  // all views of the turntable plan, 4 x 2 montage of left images
    auto views = world::render_visit(*state, rig, world::RenderOptions{}, plan, 1);
    if (!views) {
      std::fprintf(stderr, "render failed: %s\n", views.error().message.c_str());
      return 1;
    }
    const int vw = rig.image.width, vh = rig.image.height, g = 4;
    imageio::Image8 montage(4 * vw + 3 * g, 2 * vh + g, 255);
    for (std::size_t k = 0; k < views->size(); ++k) {
      const int ox = static_cast<int>(k % 4) * (vw + g), oy = static_cast<int>(k / 4) * (vh + g);
      for (int y = 0; y < vh; ++y) {
        for (int x = 0; x < vw; ++x) montage(ox + x, oy + y) = (*views)[k].left(x, y);
      }
    }
    return write(out / ("render-" + scene->id + "-v" + std::to_string(visit) + "-views.png"),
                 montage)
               ? 0
               : 1;
  }
  if (view_index < 0 || view_index >= static_cast<int>(plan.views.size())) return usage();
  auto view = world::render_view(
      *state, rig, world::RenderOptions{},
      world::view_pose(state->pose, plan.views[static_cast<std::size_t>(view_index)]), 1);
  if (!view) {
    std::fprintf(stderr, "render failed: %s\n", view.error().message.c_str());
    return 1;
  }
  const std::string stem =
      "render-" + scene->id + "-v" + std::to_string(visit) + (vga ? "-vga" : "");
  const int w = view->left.width(), h = view->left.height(), gap = 6;
  imageio::Image8 pair(2 * w + gap, h, 255);
  imageio::Image8 disparity(w, h);
  float dmax = 0;
  for (const float d : view->disparity_px.pixels()) dmax = std::max(dmax, d);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      pair(x, y) = view->left(x, y);
      pair(x + w + gap, y) = view->right(x, y);
      disparity(x, y) = static_cast<std::uint8_t>(
          dmax > 0 ? std::lround(255.0 * view->disparity_px(x, y) / dmax) : 0);
    }
  }
  bool ok = write(out / (stem + "-left.png"), view->left);
  ok = write(out / (stem + "-pair.png"), pair) && ok;
  ok = write(out / (stem + "-disparity.png"), disparity) && ok;
  world::PlanOptions po;
  po.visit = visit;
  const auto svg_path = out / ("scene-" + scene->id + "-plan.svg");
  std::ofstream(svg_path) << world::draw_plan_svg(*scene, po);
  std::printf("wrote %s\n", svg_path.string().c_str());
  return ok ? 0 : 1;
}
