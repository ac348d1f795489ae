// SVG plan drawing of scenes.
#include "marvel/sim/world/plan.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace marvel::sim::world {
namespace {

std::string escape(const std::string& s) {
  std::string out;
  for (const char c : s) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

}  // namespace

std::string draw_plan_svg(const Scene& scene, const PlanOptions& options) {
  const int nvis = static_cast<int>(scene.visits.size());
  const int visit = std::clamp(options.visit, 0, nvis);
  const auto state = scene_for_visit(scene, visit);
  const auto& poly = scene.room.floor_ft;
  double minx = 1e9, miny = 1e9, maxx = -1e9, maxy = -1e9;
  for (const Vec2 v : poly) {
    minx = std::min(minx, v.x);
    miny = std::min(miny, v.y);
    maxx = std::max(maxx, v.x);
    maxy = std::max(maxy, v.y);
  }
  const double margin = 2.0, s = options.pixels_per_ft;
  const double width = (maxx - minx + 2 * margin) * s;
  const double height = (maxy - miny + 2 * margin) * s + 24;
  auto X = [&](double x) { return (x - minx + margin) * s; };
  auto Y = [&](double y) { return (maxy - y + margin) * s + 24; };
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(1);
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height
    << "\" viewBox=\"0 0 " << width << " " << height << "\" font-family=\"sans-serif\">\n";
  o << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  o << "<text x=\"8\" y=\"18\" font-size=\"14\">" << escape(scene.name)
    << (visit > 0 ? " - visit " + std::to_string(visit) : std::string(" - base")) << " ("
    << (maxx - minx) << " x " << (maxy - miny) << " ft)</text>\n";
  // Floor with a 1 ft grid.
  o << "<polygon fill=\"#f4f1ea\" stroke=\"none\" points=\"";
  for (const Vec2 v : poly) o << X(v.x) << "," << Y(v.y) << " ";
  o << "\"/>\n<g stroke=\"#e0dccf\" stroke-width=\"0.5\">\n";
  for (double x = std::ceil(minx); x <= maxx; x += 1) {
    o << "<line x1=\"" << X(x) << "\" y1=\"" << Y(miny) << "\" x2=\"" << X(x) << "\" y2=\""
      << Y(maxy) << "\"/>\n";
  }
  for (double y = std::ceil(miny); y <= maxy; y += 1) {
    o << "<line x1=\"" << X(minx) << "\" y1=\"" << Y(y) << "\" x2=\"" << X(maxx) << "\" y2=\""
      << Y(y) << "\"/>\n";
  }
  o << "</g>\n<polygon fill=\"none\" stroke=\"black\" stroke-width=\"4\" points=\"";
  for (const Vec2 v : poly) o << X(v.x) << "," << Y(v.y) << " ";
  o << "\"/>\n";
  const std::size_t n = poly.size();
  auto wall_point = [&](int wall, double off) {
    const Vec2 a = poly[static_cast<std::size_t>(wall)];
    const Vec2 b = poly[(static_cast<std::size_t>(wall) + 1) % n];
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    return Vec2{a.x + (b.x - a.x) * off / len, a.y + (b.y - a.y) * off / len};
  };
  for (const Window& w : scene.windows) {
    const Vec2 a = wall_point(w.wall, w.offset_ft),
               b = wall_point(w.wall, w.offset_ft + w.width_ft);
    o << "<line x1=\"" << X(a.x) << "\" y1=\"" << Y(a.y) << "\" x2=\"" << X(b.x) << "\" y2=\""
      << Y(b.y) << "\" stroke=\"#6aa7e0\" stroke-width=\"6\"/>\n";
  }
  for (const Door& d : scene.doors) {
    const Vec2 a = wall_point(d.wall, d.offset_ft),
               b = wall_point(d.wall, d.offset_ft + d.width_ft);
    o << "<line x1=\"" << X(a.x) << "\" y1=\"" << Y(a.y) << "\" x2=\"" << X(b.x) << "\" y2=\""
      << Y(b.y) << "\" stroke=\"" << (d.open ? "white" : "#a0703c") << "\" stroke-width=\"6\"/>\n";
    o << "<text x=\"" << X((a.x + b.x) / 2) << "\" y=\"" << Y((a.y + b.y) / 2) - 6
      << "\" font-size=\"10\" text-anchor=\"middle\" fill=\"#7a4a1c\">" << escape(d.id)
      << (d.open ? " (open)" : "") << "</text>\n";
  }
  if (state) {
    for (const Furniture& f : state->furniture) {
      const char* fill = "#8c8c8c";
      switch (f.mobility) {
        case Mobility::fixed: fill = "#505050"; break;
        case Mobility::large: fill = "#8c8c8c"; break;
        case Mobility::small: fill = "#c8c8c8"; break;
        case Mobility::ephemeral: fill = "#f0c8c8"; break;
      }
      const char* dash = f.mobility == Mobility::ephemeral ? " stroke-dasharray=\"4,3\"" : "";
      if (f.shape == Shape::cylinder) {
        o << "<circle cx=\"" << X(f.center_ft.x) << "\" cy=\"" << Y(f.center_ft.y) << "\" r=\""
          << std::max(2.0, f.size_ft.x / 2 * s) << "\" fill=\"" << fill << "\" stroke=\"black\""
          << dash << "/>\n";
      } else {
        o << "<polygon fill=\"" << fill << "\" fill-opacity=\"0.8\" stroke=\"black\"" << dash
          << " points=\"";
        for (const Vec2 c : footprint(f)) o << X(c.x) << "," << Y(c.y) << " ";
        o << "\"/>\n";
        // Front edge marker.
        const Vec2 fc{f.center_ft.x + std::cos(f.facing_rad) * f.size_ft.y / 2,
                      f.center_ft.y + std::sin(f.facing_rad) * f.size_ft.y / 2};
        o << "<circle cx=\"" << X(fc.x) << "\" cy=\"" << Y(fc.y) << "\" r=\"2\" fill=\"black\"/>\n";
      }
      if (options.labels) {
        o << "<text x=\"" << X(f.center_ft.x) << "\" y=\"" << Y(f.center_ft.y) + 3
          << "\" font-size=\"9\" text-anchor=\"middle\">" << escape(f.id) << "</text>\n";
      }
    }
  }
  for (int i = 0; i < nvis; ++i) {
    const bool chosen = (i + 1) == visit;
    if (!options.show_all_poses && !chosen) continue;
    const Pose& p = scene.visits[static_cast<std::size_t>(i)].pose;
    const double x = X(p.position_ft.x), y = Y(p.position_ft.y);
    const double dx = std::cos(p.heading_rad), dy = -std::sin(p.heading_rad);
    const char* colour = chosen ? "#d02020" : "#2050c0";
    o << "<circle cx=\"" << x << "\" cy=\"" << y << "\" r=\"5\" fill=\"" << colour << "\"/>\n";
    o << "<line x1=\"" << x << "\" y1=\"" << y << "\" x2=\"" << x + dx * 0.9 * s << "\" y2=\""
      << y + dy * 0.9 * s << "\" stroke=\"" << colour << "\" stroke-width=\"2\"/>\n";
    o << "<text x=\"" << x + 6 << "\" y=\"" << y - 6 << "\" font-size=\"10\" fill=\"" << colour
      << "\">" << (i + 1) << "</text>\n";
  }
  o << "<line x1=\"" << X(minx) << "\" y1=\"" << height - 6 << "\" x2=\"" << X(minx) + 5 * s
    << "\" y2=\"" << height - 6 << "\" stroke=\"black\" stroke-width=\"2\"/>\n"
    << "<text x=\"" << X(minx) + 5 * s + 4 << "\" y=\"" << height - 3
    << "\" font-size=\"10\">5 ft</text>\n";
  o << "</svg>\n";
  return o.str();
}

}  // namespace marvel::sim::world
