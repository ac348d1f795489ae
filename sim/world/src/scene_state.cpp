// Scene state per visit (applying the visits' changes in order), lengths, footprint geometry.
#include "marvel/sim/world/scene.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>

namespace marvel::sim::world {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

/// "8", "8.5", "5/8", "8 5/8" (a non-negative number with an optional fraction).
std::optional<double> parse_mixed_number(std::string_view s) {
  s = trim(s);
  if (s.empty()) return std::nullopt;
  auto parse_plain = [](std::string_view t) -> std::optional<double> {
    t = trim(t);
    if (t.empty()) return std::nullopt;
    double v = 0;
    const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec != std::errc() || ptr != t.data() + t.size() || v < 0 || !std::isfinite(v)) {
      return std::nullopt;
    }
    return v;
  };
  double whole = 0.0;
  const auto space = s.find(' ');
  std::string_view frac = s;
  if (space != std::string_view::npos) {
    const auto w = parse_plain(s.substr(0, space));
    if (!w) return std::nullopt;
    whole = *w;
    frac = trim(s.substr(space + 1));
    if (frac.find('/') == std::string_view::npos) return std::nullopt;
  }
  const auto slash = frac.find('/');
  if (slash == std::string_view::npos) {
    const auto v = parse_plain(frac);
    if (!v) return std::nullopt;
    return whole + *v;
  }
  const auto num = parse_plain(frac.substr(0, slash));
  const auto den = parse_plain(frac.substr(slash + 1));
  if (!num || !den || *den == 0.0) return std::nullopt;
  return whole + *num / *den;
}

Vec2 rotate(Vec2 v, double a) {
  const double c = std::cos(a), s = std::sin(a);
  return {c * v.x - s * v.y, s * v.x + c * v.y};
}

double point_segment_distance(Vec2 p, Vec2 a, Vec2 b) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double len2 = dx * dx + dy * dy;
  double t = len2 > 0 ? ((p.x - a.x) * dx + (p.y - a.y) * dy) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(p.x - (a.x + t * dx), p.y - (a.y + t * dy));
}

}  // namespace

std::optional<double> parse_length_ft(std::string_view text) {
  std::string_view s = trim(text);
  if (s.empty()) return std::nullopt;
  bool negative = false;
  if (s.front() == '-') {
    negative = true;
    s = trim(s.substr(1));
  }
  double feet = 0.0;
  const auto foot = s.find('\'');
  if (foot != std::string_view::npos) {
    const auto f = parse_mixed_number(s.substr(0, foot));
    if (!f) return std::nullopt;
    feet = *f;
    s = trim(s.substr(foot + 1));
  }
  if (!s.empty()) {
    if (s.back() == '"') {
      const auto in = parse_mixed_number(s.substr(0, s.size() - 1));
      if (!in) return std::nullopt;
      feet += *in / 12.0;
    } else if (foot == std::string_view::npos) {
      const auto f = parse_mixed_number(s);  // plain decimal feet
      if (!f) return std::nullopt;
      feet = *f;
    } else {
      return std::nullopt;
    }
  } else if (foot == std::string_view::npos) {
    return std::nullopt;
  }
  return negative ? -feet : feet;
}

std::vector<Vec2> footprint(const Furniture& item) {
  const double hw = item.size_ft.x / 2, hd = item.size_ft.y / 2;
  // Local frame: +y along the facing direction, +x to its right.
  const double a = item.facing_rad - 1.5707963267948966;
  const Vec2 local[4] = {{-hw, -hd}, {hw, -hd}, {hw, hd}, {-hw, hd}};
  std::vector<Vec2> out;
  for (const Vec2 l : local) {
    const Vec2 r = item.shape == Shape::cylinder ? l : rotate(l, a);
    out.push_back({item.center_ft.x + r.x, item.center_ft.y + r.y});
  }
  return out;
}

double distance_to_footprint(const Furniture& item, Vec2 p) {
  if (item.shape == Shape::cylinder) {
    return std::max(
        0.0, std::hypot(p.x - item.center_ft.x, p.y - item.center_ft.y) - item.size_ft.x / 2);
  }
  const Vec2 d = rotate({p.x - item.center_ft.x, p.y - item.center_ft.y},
                        -(item.facing_rad - 1.5707963267948966));
  const double ex = std::max(0.0, std::abs(d.x) - item.size_ft.x / 2);
  const double ey = std::max(0.0, std::abs(d.y) - item.size_ft.y / 2);
  return std::hypot(ex, ey);
}

bool inside_polygon(const std::vector<Vec2>& polygon, Vec2 p, double tol_ft) {
  bool inside = false;
  const std::size_t n = polygon.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Vec2 a = polygon[i], b = polygon[j];
    if ((a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x) {
      inside = !inside;
    }
  }
  if (inside) return true;
  return tol_ft > 0 && distance_to_boundary(polygon, p) <= tol_ft;
}

double distance_to_boundary(const std::vector<Vec2>& polygon, Vec2 p) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    best = std::min(best, point_segment_distance(p, polygon[i], polygon[(i + 1) % polygon.size()]));
  }
  return best;
}

SceneResult<SceneState> scene_for_visit(const Scene& scene, int visit) {
  if (visit < 0 || visit > static_cast<int>(scene.visits.size())) {
    return std::unexpected(SceneError{
        SceneErrorKind::out_of_range, scene.file, 0, "visit",
        "visit " + std::to_string(visit) + " outside 0.." + std::to_string(scene.visits.size())});
  }
  SceneState state;
  state.id = scene.id;
  state.name = scene.name;
  state.visit = visit;
  state.room = scene.room;
  state.doors = scene.doors;
  state.windows = scene.windows;
  state.lighting = scene.lighting;
  state.furniture = scene.furniture;
  if (!scene.visits.empty()) {
    state.pose = scene.visits.front().pose;
  } else {
    double cx = 0, cy = 0;
    for (const Vec2 v : scene.room.floor_ft) {
      cx += v.x;
      cy += v.y;
    }
    const auto n = static_cast<double>(std::max<std::size_t>(1, scene.room.floor_ft.size()));
    state.pose.position_ft = {cx / n, cy / n};
  }
  auto find = [&](const std::string& id) {
    return std::find_if(state.furniture.begin(), state.furniture.end(),
                        [&](const Furniture& f) { return f.id == id; });
  };
  for (int i = 0; i < visit; ++i) {
    const Visit& v = scene.visits[static_cast<std::size_t>(i)];
    for (const std::string& id : v.removes) {
      const auto it = find(id);
      if (it == state.furniture.end()) {
        return std::unexpected(SceneError{SceneErrorKind::bad_reference, scene.file, v.where.line,
                                          v.where.key + ".remove",
                                          "no object '" + id + "' to remove at this visit"});
      }
      state.furniture.erase(it);
    }
    for (const Furniture& f : v.adds) state.furniture.push_back(f);
    for (const Move& m : v.moves) {
      const auto it = find(m.id);
      if (it == state.furniture.end()) {
        return std::unexpected(SceneError{SceneErrorKind::bad_reference, scene.file, m.where.line,
                                          m.where.key + ".id",
                                          "no object '" + m.id + "' to move at this visit"});
      }
      if (m.center_ft) it->center_ft = *m.center_ft;
      if (m.by_ft) {
        it->center_ft.x += m.by_ft->x;
        it->center_ft.y += m.by_ft->y;
      }
      if (m.facing_rad) it->facing_rad = *m.facing_rad;
      it->where = m.where;  // later errors about the object point at its last move
    }
    if (i == visit - 1) {
      for (const Furniture& f : v.ephemeral) state.furniture.push_back(f);
      state.pose = v.pose;
    }
  }
  return state;
}

}  // namespace marvel::sim::world
