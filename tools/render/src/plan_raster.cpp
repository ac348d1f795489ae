// Scanline rasteriser of plan polygons, strokes and circles, and the plan drawn with it.
#include "marvel/tools/render/plan_raster.hpp"

#include "marvel/imageio/draw.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

namespace marvel::tools::render {
namespace {

using imageio::Rgb8;
using world::Vec2;

constexpr Rgb8 kWhite{255, 255, 255};
constexpr Rgb8 kBlack{0, 0, 0};
constexpr Rgb8 kFloor{0xf4, 0xf1, 0xea};
constexpr Rgb8 kGrid{0xe0, 0xdc, 0xcf};
constexpr Rgb8 kWindow{0x6a, 0xa7, 0xe0};
constexpr Rgb8 kDoor{0xa0, 0x70, 0x3c};
constexpr Rgb8 kChosen{0xd0, 0x20, 0x20};
constexpr Rgb8 kOther{0x20, 0x50, 0xc0};

Rgb8 mobility_colour(world::Mobility mobility) {
  switch (mobility) {
    case world::Mobility::fixed: return {0x50, 0x50, 0x50};
    case world::Mobility::large: return {0x8c, 0x8c, 0x8c};
    case world::Mobility::small: return {0xc8, 0xc8, 0xc8};
    case world::Mobility::ephemeral: return {0xf0, 0xc8, 0xc8};
  }
  return {0x8c, 0x8c, 0x8c};
}

std::uint8_t mix(std::uint8_t under, std::uint8_t over, double opacity) {
  return static_cast<std::uint8_t>(
      std::lround(static_cast<double>(under) + (static_cast<double>(over) - under) * opacity));
}

}  // namespace

Canvas::Canvas(int width, int height, Rgb8 background)
    : image_(std::max(1, width), std::max(1, height), background) {}

void Canvas::blend(int x, int y, Rgb8 colour, double opacity) {
  if (x < 0 || y < 0 || x >= image_.width() || y >= image_.height()) return;
  Rgb8& p = image_(x, y);
  if (opacity >= 1.0) {
    p = colour;
  } else {
    p = Rgb8{mix(p.r, colour.r, opacity), mix(p.g, colour.g, opacity), mix(p.b, colour.b, opacity)};
  }
}

void Canvas::fill_polygon(const std::vector<Vec2>& points, Rgb8 colour, double opacity) {
  if (points.size() < 3) return;
  double ymin = points[0].y;
  double ymax = points[0].y;
  for (const Vec2 p : points) {
    ymin = std::min(ymin, p.y);
    ymax = std::max(ymax, p.y);
  }
  const int y0 = std::max(0, static_cast<int>(std::floor(ymin)));
  const int y1 = std::min(image_.height() - 1, static_cast<int>(std::ceil(ymax)));
  std::vector<double> xs;
  for (int y = y0; y <= y1; ++y) {
    const double yc = y + 0.5;  // sample at the pixel centre
    xs.clear();
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Vec2 a = points[i];
      const Vec2 b = points[(i + 1) % points.size()];
      if ((a.y <= yc) == (b.y <= yc)) continue;  // edge does not cross this scanline
      xs.push_back(a.x + (yc - a.y) * (b.x - a.x) / (b.y - a.y));
    }
    std::ranges::sort(xs);
    for (std::size_t i = 0; i + 1 < xs.size(); i += 2) {
      // Pixels whose centre x + 0.5 lies in [xs[i], xs[i+1]).
      const int xa = std::max(0, static_cast<int>(std::ceil(xs[i] - 0.5)));
      const int xb = std::min(image_.width() - 1, static_cast<int>(std::ceil(xs[i + 1] - 0.5)) - 1);
      for (int x = xa; x <= xb; ++x) blend(x, y, colour, opacity);
    }
  }
}

void Canvas::line(Vec2 a, Vec2 b, double width, Rgb8 colour) {
  const double dx = b.x - a.x;
  const double dy = b.y - a.y;
  const double len = std::hypot(dx, dy);
  const double h = std::max(width, 1.0) / 2;
  if (len < 1e-9) {
    fill_polygon({{a.x - h, a.y - h}, {a.x + h, a.y - h}, {a.x + h, a.y + h}, {a.x - h, a.y + h}},
                 colour);
    return;
  }
  const double nx = -dy / len * h;
  const double ny = dx / len * h;
  fill_polygon(
      {{a.x + nx, a.y + ny}, {b.x + nx, b.y + ny}, {b.x - nx, b.y - ny}, {a.x - nx, a.y - ny}},
      colour);
}

void Canvas::outline(const std::vector<Vec2>& points, double width, Rgb8 colour) {
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec2 a = points[i];
    const Vec2 b = points[(i + 1) % points.size()];
    line(a, b, width, colour);
    fill_circle(a, width / 2, colour);  // round joins
  }
}

void Canvas::dashed_outline(const std::vector<Vec2>& points, double width, double dash, double gap,
                            Rgb8 colour) {
  const double period = std::max(dash + gap, 1.0);
  double phase = 0.0;  // distance along the outline
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec2 a = points[i];
    const Vec2 b = points[(i + 1) % points.size()];
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    if (len < 1e-9) continue;
    for (double t = 0; t < len;) {
      const double in_period = std::fmod(phase + t, period);
      const bool on = in_period < dash;
      const double step = std::min(len - t, on ? dash - in_period : period - in_period);
      if (on) {
        const Vec2 p{a.x + (b.x - a.x) * t / len, a.y + (b.y - a.y) * t / len};
        const Vec2 q{a.x + (b.x - a.x) * (t + step) / len, a.y + (b.y - a.y) * (t + step) / len};
        line(p, q, width, colour);
      }
      t += std::max(step, 1e-6);
    }
    phase += len;
  }
}

void Canvas::fill_circle(Vec2 centre, double radius, Rgb8 colour) {
  const int x0 = static_cast<int>(std::floor(centre.x - radius));
  const int x1 = static_cast<int>(std::ceil(centre.x + radius));
  const int y0 = static_cast<int>(std::floor(centre.y - radius));
  const int y1 = static_cast<int>(std::ceil(centre.y + radius));
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const double dx = x + 0.5 - centre.x;
      const double dy = y + 0.5 - centre.y;
      if (dx * dx + dy * dy <= radius * radius) blend(x, y, colour, 1.0);
    }
  }
}

void Canvas::digits(Vec2 at, int value, int scale, Rgb8 colour) {
  imageio::draw_text(image_, static_cast<int>(std::lround(at.x)),
                     static_cast<int>(std::lround(at.y)),
                     std::to_string(value < 0 ? -value : value), scale, colour);
}

imageio::ImageRgb8 rasterise_plan(const world::Scene& scene, const world::PlanOptions& options) {
  const int nvis = static_cast<int>(scene.visits.size());
  const int visit = std::clamp(options.visit, 0, nvis);
  const auto state = world::scene_for_visit(scene, visit);
  const auto& poly = scene.room.floor_ft;
  double minx = 0, miny = 0, maxx = 1, maxy = 1;
  if (!poly.empty()) {
    minx = maxx = poly[0].x;
    miny = maxy = poly[0].y;
    for (const Vec2 v : poly) {
      minx = std::min(minx, v.x);
      miny = std::min(miny, v.y);
      maxx = std::max(maxx, v.x);
      maxy = std::max(maxy, v.y);
    }
  }
  const double margin = 2.0;
  const double s = options.pixels_per_ft > 0 ? options.pixels_per_ft : 30.0;
  const double width = (maxx - minx + 2 * margin) * s;
  const double height = (maxy - miny + 2 * margin) * s + 24;
  const auto X = [&](double x) { return (x - minx + margin) * s; };
  const auto Y = [&](double y) { return (maxy - y + margin) * s + 24; };
  const auto P = [&](Vec2 v) { return Vec2{X(v.x), Y(v.y)}; };
  Canvas canvas(static_cast<int>(std::ceil(width)), static_cast<int>(std::ceil(height)), kWhite);

  std::vector<Vec2> floor;
  for (const Vec2 v : poly) floor.push_back(P(v));
  canvas.fill_polygon(floor, kFloor);
  for (double x = std::ceil(minx); x <= maxx; x += 1) {
    canvas.line({X(x), Y(miny)}, {X(x), Y(maxy)}, 1.0, kGrid);
  }
  for (double y = std::ceil(miny); y <= maxy; y += 1) {
    canvas.line({X(minx), Y(y)}, {X(maxx), Y(y)}, 1.0, kGrid);
  }
  canvas.outline(floor, 4.0, kBlack);

  const std::size_t n = poly.size();
  const auto wall_point = [&](int wall, double off) {
    const Vec2 a = poly[static_cast<std::size_t>(wall) % n];
    const Vec2 b = poly[(static_cast<std::size_t>(wall) + 1) % n];
    const double len = std::max(std::hypot(b.x - a.x, b.y - a.y), 1e-9);
    return Vec2{a.x + (b.x - a.x) * off / len, a.y + (b.y - a.y) * off / len};
  };
  if (n >= 2) {
    for (const world::Window& w : scene.windows) {
      canvas.line(P(wall_point(w.wall, w.offset_ft)),
                  P(wall_point(w.wall, w.offset_ft + w.width_ft)), 6.0, kWindow);
    }
    for (const world::Door& d : scene.doors) {
      canvas.line(P(wall_point(d.wall, d.offset_ft)),
                  P(wall_point(d.wall, d.offset_ft + d.width_ft)), 6.0, d.open ? kWhite : kDoor);
    }
  }
  if (state) {
    for (const world::Furniture& f : state->furniture) {
      const Rgb8 fill = mobility_colour(f.mobility);
      const bool dashed = f.mobility == world::Mobility::ephemeral;
      if (f.shape == world::Shape::cylinder) {
        const double r = std::max(2.0, f.size_ft.x / 2 * s);
        canvas.fill_circle(P(f.center_ft), r + 1, kBlack);
        canvas.fill_circle(P(f.center_ft), r, fill);
        continue;
      }
      std::vector<Vec2> corners;
      for (const Vec2 c : world::footprint(f)) corners.push_back(P(c));
      canvas.fill_polygon(corners, fill, 0.8);
      if (dashed) {
        canvas.dashed_outline(corners, 1.0, 4.0, 3.0, kBlack);
      } else {
        canvas.outline(corners, 1.0, kBlack);
      }
      const Vec2 front{f.center_ft.x + std::cos(f.facing_rad) * f.size_ft.y / 2,
                       f.center_ft.y + std::sin(f.facing_rad) * f.size_ft.y / 2};
      canvas.fill_circle(P(front), 2.0, kBlack);
    }
  }
  for (int i = 0; i < nvis; ++i) {
    const bool chosen = (i + 1) == visit;
    if (!options.show_all_poses && !chosen) continue;
    const world::Pose& pose = scene.visits[static_cast<std::size_t>(i)].pose;
    const Vec2 c = P(pose.position_ft);
    const Vec2 tip{c.x + std::cos(pose.heading_rad) * 0.9 * s,
                   c.y - std::sin(pose.heading_rad) * 0.9 * s};
    const Rgb8 colour = chosen ? kChosen : kOther;
    canvas.fill_circle(c, 5.0, colour);
    canvas.line(c, tip, 2.0, colour);
    canvas.digits({c.x + 6, c.y - 16}, i + 1, 2, colour);
  }
  canvas.line({X(minx), height - 6}, {X(minx) + 5 * s, height - 6}, 2.0, kBlack);
  canvas.digits({X(minx) + 5 * s + 4, height - 12}, 5, 2, kBlack);
  return canvas.image();
}

}  // namespace marvel::tools::render
