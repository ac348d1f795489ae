// A scene's top-down plan rasterised into an RGB image (the PNG twin of world::draw_plan_svg).
#pragma once

#include <vector>

#include "marvel/imageio/image.hpp"
#include "marvel/sim/world/plan.hpp"
#include "marvel/sim/world/scene.hpp"

namespace marvel::tools::render {

namespace world = ::marvel::sim::world;

/// A small RGB canvas with anti-aliasing-free primitives (pixel centres are sampled).
class Canvas {
 public:
  Canvas(int width, int height, imageio::Rgb8 background);

  /// Fills a simple or self-intersecting polygon (even-odd rule) given in pixel coordinates;
  /// `opacity` in [0, 1] blends over what is there.
  void fill_polygon(const std::vector<world::Vec2>& points, imageio::Rgb8 colour,
                    double opacity = 1.0);
  /// A straight stroke of `width` pixels between two points (a filled rectangle).
  void line(world::Vec2 a, world::Vec2 b, double width, imageio::Rgb8 colour);
  /// A closed outline through the points.
  void outline(const std::vector<world::Vec2>& points, double width, imageio::Rgb8 colour);
  /// A dashed closed outline (dash and gap lengths in pixels).
  void dashed_outline(const std::vector<world::Vec2>& points, double width, double dash, double gap,
                      imageio::Rgb8 colour);
  void fill_circle(world::Vec2 centre, double radius, imageio::Rgb8 colour);
  /// Decimal digits in a 3 x 5 pixel font scaled by `scale`, top-left at `at`.
  void digits(world::Vec2 at, int value, int scale, imageio::Rgb8 colour);

  [[nodiscard]] const imageio::ImageRgb8& image() const noexcept { return image_; }

 private:
  void blend(int x, int y, imageio::Rgb8 colour, double opacity);

  imageio::ImageRgb8 image_;
};

/// The plan of `scene` as draw_plan_svg draws it (same scale, layout and colours: floor with a
/// 1 ft grid, walls, windows, doors, furniture shaded by mobility with front markers, visit
/// poses as arrows with their numbers, a 5 ft scale bar), without the text labels.
[[nodiscard]] imageio::ImageRgb8 rasterise_plan(const world::Scene& scene,
                                                const world::PlanOptions& options = {});

}  // namespace marvel::tools::render
