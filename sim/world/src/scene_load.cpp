// Scene file loader: TOML (toml++) into typed scene structs, with errors naming file/line/key.
#include "marvel/sim/world/scene.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <initializer_list>
#include <map>
#include <numbers>
#include <set>
#include <span>
#include <sstream>
#include <utility>

#include "marvel/hal/config/toml_values.hpp"

namespace marvel::sim::world {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

/// Thrown inside the loader only; load_scene/parse_scene turn it into a value.
struct LoadFailure {
  SceneError error;
};

SceneErrorKind kind_of(hal::config::ValueIssue issue) noexcept {
  return hal::config::code_for(
      issue, {SceneErrorKind::wrong_type, SceneErrorKind::out_of_range, SceneErrorKind::bad_value});
}

class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(SceneErrorKind kind, const toml::node* node, const std::string& key,
                         const std::string& message) const {
    const int line = node ? static_cast<int>(node->source().begin.line) : 0;
    throw LoadFailure{SceneError{kind, file_, line, key, message}};
  }
  [[noreturn]] void fail_at(SceneErrorKind kind, int line, const std::string& key,
                            const std::string& message) const {
    throw LoadFailure{SceneError{kind, file_, line, key, message}};
  }

  /// Every key of `table` must be in `allowed`.
  void check_keys(const toml::table& table, const std::string& path,
                  std::initializer_list<std::string_view> allowed) const {
    const std::span<const std::string_view> list(allowed.begin(), allowed.size());
    const auto unknown = hal::config::unknown_keys(table, list);
    if (unknown.empty()) return;
    const toml::key& k = *unknown.front();
    std::string message = "unknown key '";
    message.append(k.str()).append("' (allowed: ").append(hal::config::joined(list)).append(")");
    fail_at(SceneErrorKind::unknown_key, static_cast<int>(k.source().begin.line),
            join(path, std::string(k.str())), message);
  }

  /// The value, or the scene error saying what is wrong with it.
  template <class T>
  T checked(hal::config::ValueResult<T> value, const toml::node& node,
            const std::string& key) const {
    if (!value) fail(kind_of(value.error().issue), &node, key, value.error().message);
    return std::move(*value);
  }

  static std::string join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }
  static std::string index(const std::string& path, std::size_t i) {
    return path + "[" + std::to_string(i) + "]";
  }

  const toml::node& require(const toml::table& table, const std::string& path,
                            std::string_view key) const {
    const toml::node* node = table.get(key);
    if (!node) {
      fail(SceneErrorKind::missing_key, &table, join(path, std::string(key)),
           "missing required key '" + std::string(key) + "'");
    }
    return *node;
  }

  const toml::table& as_table(const toml::node& node, const std::string& key) const {
    return *checked(hal::config::table_value(node), node, key);
  }
  const toml::array& as_array(const toml::node& node, const std::string& key) const {
    return *checked(hal::config::array_value(node), node, key);
  }
  /// An array of tables ([[x]]); a single table is not accepted.
  const toml::array& as_table_array(const toml::node& node, const std::string& key) const {
    const toml::array& array = as_array(node, key);
    for (std::size_t i = 0; i < array.size(); ++i) {
      if (!array[i].is_table()) {
        checked(hal::config::table_value(array[i]), array[i], index(key, i));
      }
    }
    return array;
  }

  double number(const toml::node& node, const std::string& key) const {
    return checked(hal::config::number_value(node, hal::config::Range{}), node, key);
  }
  double number_in(const toml::node& node, const std::string& key, double lo, double hi) const {
    return checked(hal::config::number_value(node, hal::config::closed(lo, hi)), node, key);
  }
  int integer_in(const toml::node& node, const std::string& key, int lo, int hi) const {
    return static_cast<int>(
        checked(hal::config::integer_value(node, hal::config::closed(lo, hi)), node, key));
  }
  std::string string(const toml::node& node, const std::string& key) const {
    return checked(hal::config::string_value(node, hal::config::Range{}), node, key);
  }
  bool boolean(const toml::node& node, const std::string& key) const {
    return checked(hal::config::boolean_value(node), node, key);
  }
  /// A length: a number of feet or a feet-inches string.
  double length(const toml::node& node, const std::string& key) const {
    if (node.is_string()) {
      const auto v = parse_length_ft(node.as_string()->get());
      if (!v) {
        fail(SceneErrorKind::bad_value, &node, key,
             "malformed length '" + node.as_string()->get() +
                 "' (use feet as a number, or strings like 17'8\" or 44 5/8\")");
      }
      return *v;
    }
    if (node.is_integer() || node.is_floating_point()) return number(node, key);
    fail(SceneErrorKind::wrong_type, &node, key, "expected a length (number of feet or string)");
  }
  double length_in(const toml::node& node, const std::string& key, double lo, double hi) const {
    const double v = length(node, key);
    if (const hal::config::Range range = hal::config::closed(lo, hi); !range.contains(v)) {
      fail(SceneErrorKind::out_of_range, &node, key,
           hal::config::shortest(v) + " ft (" + range.describe() + " ft)");
    }
    return v;
  }
  /// A fixed-size array of lengths.
  std::vector<double> lengths(const toml::node& node, const std::string& key, std::size_t n,
                              double lo, double hi) const {
    const toml::array& array = as_array(node, key);
    if (array.size() != n) {
      fail(SceneErrorKind::wrong_type, &node, key,
           "expected an array of " + std::to_string(n) + " lengths, got " +
               std::to_string(array.size()));
    }
    std::vector<double> out;
    for (std::size_t i = 0; i < n; ++i) out.push_back(length_in(array[i], index(key, i), lo, hi));
    return out;
  }
  Vec2 point(const toml::node& node, const std::string& key) const {
    const auto v = lengths(node, key, 2, -1000.0, 1000.0);
    return {v[0], v[1]};
  }

  template <class E>
  E enumeration(const toml::node& node, const std::string& key,
                std::initializer_list<std::pair<std::string_view, E>> names) const {
    const std::string s = string(node, key);
    for (auto& [n, e] : names) {
      if (n == s) return e;
    }
    std::string list;
    for (auto& [n, e] : names) list += (list.empty() ? "" : ", ") + std::string(n);
    fail(SceneErrorKind::bad_value, &node, key, "unknown value '" + s + "' (one of: " + list + ")");
  }

  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

const std::initializer_list<std::pair<std::string_view, TextureKind>> kTextureNames = {
    {"none", TextureKind::none},           {"speckle", TextureKind::speckle},
    {"grain", TextureKind::grain},         {"stripes", TextureKind::stripes},
    {"stripes_h", TextureKind::stripes_h}, {"text", TextureKind::text},
    {"books", TextureKind::books},         {"panel", TextureKind::panel},
    {"tiles", TextureKind::tiles},         {"mullions", TextureKind::mullions},
};

const std::initializer_list<std::pair<std::string_view, FurnitureKind>> kKindNames = {
    {"bookcase", FurnitureKind::bookcase},
    {"desk", FurnitureKind::desk},
    {"table", FurnitureKind::table},
    {"cabinet", FurnitureKind::cabinet},
    {"whiteboard", FurnitureKind::whiteboard},
    {"poster", FurnitureKind::poster},
    {"chair", FurnitureKind::chair},
    {"crate", FurnitureKind::crate},
    {"box", FurnitureKind::box},
    {"pipe", FurnitureKind::pipe},
    {"pole", FurnitureKind::pole},
    {"person", FurnitureKind::person},
    {"bag", FurnitureKind::bag},
    {"shadow", FurnitureKind::shadow},
    {"other", FurnitureKind::other},
};

const std::initializer_list<std::pair<std::string_view, Mobility>> kMobilityNames = {
    {"fixed", Mobility::fixed},
    {"large", Mobility::large},
    {"small", Mobility::small},
    {"ephemeral", Mobility::ephemeral},
};

Surface make_surface(double grey, TextureKind texture, double scale_ft, double contrast) {
  Surface s;
  s.grey = grey;
  s.texture = texture;
  s.scale_ft = scale_ft;
  s.contrast = contrast;
  return s;
}

struct KindDefaults {
  Surface surface, front, top;
  Mobility mobility = Mobility::large;
  double elevation_ft = 0.0;
};

KindDefaults defaults_for(FurnitureKind kind) {
  KindDefaults d;
  using T = TextureKind;
  switch (kind) {
    case FurnitureKind::bookcase:
      d.surface = make_surface(105, T::grain, 0.15, 0.25);
      d.front = make_surface(100, T::books, 1.05, 0.5);
      d.top = d.surface;
      break;
    case FurnitureKind::desk:
    case FurnitureKind::table:
      d.surface = make_surface(95, T::grain, 0.2, 0.2);
      d.front = make_surface(95, T::panel, 0.8, 0.3);
      d.top = make_surface(175, T::text, 0.12, 0.35);
      break;
    case FurnitureKind::cabinet:
      d.surface = make_surface(140, T::speckle, 0.1, 0.08);
      d.front = make_surface(145, T::panel, 1.1, 0.35);
      d.top = make_surface(150, T::speckle, 0.1, 0.1);
      break;
    case FurnitureKind::whiteboard:
      d.surface = make_surface(225, T::text, 0.35, 0.45);
      d.elevation_ft = 3.0;
      break;
    case FurnitureKind::poster:
      d.surface = make_surface(150, T::text, 0.2, 0.6);
      d.elevation_ft = 4.0;
      break;
    case FurnitureKind::chair:
      d.surface = make_surface(55, T::speckle, 0.08, 0.2);
      d.mobility = Mobility::small;
      break;
    case FurnitureKind::crate: d.surface = make_surface(150, T::grain, 0.25, 0.35); break;
    case FurnitureKind::box:
      d.surface = make_surface(170, T::text, 0.15, 0.3);
      d.mobility = Mobility::small;
      break;
    case FurnitureKind::pipe:
    case FurnitureKind::pole:
      d.surface = make_surface(80, T::speckle, 0.05, 0.1);
      d.mobility = Mobility::fixed;
      break;
    case FurnitureKind::person:
      d.surface = make_surface(90, T::speckle, 0.1, 0.2);
      d.surface.split_ft = 2.9;
      d.surface.grey2 = 45;
      d.mobility = Mobility::ephemeral;
      break;
    case FurnitureKind::bag:
      d.surface = make_surface(50, T::speckle, 0.05, 0.2);
      d.mobility = Mobility::ephemeral;
      break;
    case FurnitureKind::shadow:
      d.surface = make_surface(70, T::none, 0.2, 0.0);
      d.mobility = Mobility::ephemeral;
      break;
    case FurnitureKind::other: d.surface = make_surface(128, T::speckle, 0.2, 0.2); break;
  }
  if (kind != FurnitureKind::bookcase && kind != FurnitureKind::desk &&
      kind != FurnitureKind::table && kind != FurnitureKind::cabinet) {
    d.front = d.surface;
    d.top = d.surface;
  }
  return d;
}

class SceneLoader {
 public:
  explicit SceneLoader(std::string file) : r_(std::move(file)) {}

  Scene load(const toml::table& root) {
    r_.check_keys(root, "", {"scene", "surfaces", "room", "lighting", "visit"});
    Scene scene;
    scene.file = r_.file();
    if (const auto* s = root.get("surfaces")) named_surfaces_ = &r_.as_table(*s, "surfaces");

    const auto& meta = r_.as_table(r_.require(root, "", "scene"), "scene");
    r_.check_keys(meta, "scene", {"id", "name", "description"});
    scene.id = r_.string(r_.require(meta, "scene", "id"), "scene.id");
    scene.name = meta.get("name") ? r_.string(*meta.get("name"), "scene.name") : scene.id;
    if (const auto* d = meta.get("description")) (void)r_.string(*d, "scene.description");

    const auto& room = r_.as_table(r_.require(root, "", "room"), "room");
    read_room(room, scene);
    if (const auto* l = root.get("lighting")) {
      read_lighting(r_.as_table(*l, "lighting"), scene.lighting);
    }
    if (const auto* v = root.get("visit")) {
      const auto& visits = r_.as_table_array(*v, "visit");
      for (std::size_t i = 0; i < visits.size(); ++i) {
        scene.visits.push_back(read_visit(*visits[i].as_table(), Reader::index("visit", i)));
      }
    }
    validate(scene);
    return scene;
  }

 private:
  Surface read_surface(const toml::node& node, const std::string& key, Surface base,
                       int depth = 0) const {
    if (node.is_string()) {
      const std::string name = node.as_string()->get();
      const toml::node* named = named_surfaces_ ? named_surfaces_->get(name) : nullptr;
      if (!named) {
        r_.fail(SceneErrorKind::bad_reference, &node, key,
                "no surface named '" + name + "' in [surfaces]");
      }
      if (depth > 8) r_.fail(SceneErrorKind::bad_reference, &node, key, "surface cycle");
      return read_surface(*named, "surfaces." + name, base, depth + 1);
    }
    const auto& t = r_.as_table(node, key);
    r_.check_keys(t, key,
                  {"base", "grey", "texture", "scale", "contrast", "split", "grey2", "emissive"});
    Surface s = base;
    if (const auto* b = t.get("base"))
      s = read_surface(*b, Reader::join(key, "base"), s, depth + 1);
    if (const auto* v = t.get("grey")) s.grey = r_.number_in(*v, Reader::join(key, "grey"), 0, 255);
    if (const auto* v = t.get("texture")) {
      s.texture = r_.enumeration(*v, Reader::join(key, "texture"), kTextureNames);
    }
    if (const auto* v = t.get("scale")) {
      s.scale_ft = r_.length_in(*v, Reader::join(key, "scale"), 0.005, 100.0);
    }
    if (const auto* v = t.get("contrast")) {
      s.contrast = r_.number_in(*v, Reader::join(key, "contrast"), 0, 1);
    }
    if (const auto* v = t.get("split")) {
      s.split_ft = r_.length_in(*v, Reader::join(key, "split"), 0, 100);
    }
    if (const auto* v = t.get("grey2")) {
      s.grey2 = r_.number_in(*v, Reader::join(key, "grey2"), 0, 255);
    }
    if (const auto* v = t.get("emissive"))
      s.emissive = r_.boolean(*v, Reader::join(key, "emissive"));
    return s;
  }

  void read_room(const toml::table& t, Scene& scene) {
    const std::string key = "room";
    r_.check_keys(t, key,
                  {"floor", "size", "wall_height", "wall", "floor_surface", "ceiling",
                   "floor_reflectance", "door", "window", "furniture"});
    Room& room = scene.room;
    const bool has_floor = t.get("floor") != nullptr;
    const bool has_size = t.get("size") != nullptr;
    if (has_floor == has_size) {
      r_.fail(has_floor ? SceneErrorKind::bad_value : SceneErrorKind::missing_key, &t, "room.floor",
              "give exactly one of room.floor (polygon) or room.size ([x, y])");
    }
    if (has_size) {
      const auto v = r_.lengths(*t.get("size"), "room.size", 2, 1.0, 500.0);
      room.floor_ft = {{0, 0}, {v[0], 0}, {v[0], v[1]}, {0, v[1]}};
    } else {
      const auto& a = r_.as_array(*t.get("floor"), "room.floor");
      if (a.size() < 3) {
        r_.fail(SceneErrorKind::out_of_range, t.get("floor"), "room.floor",
                "a floor polygon needs at least 3 vertices");
      }
      for (std::size_t i = 0; i < a.size(); ++i) {
        room.floor_ft.push_back(r_.point(a[i], Reader::index("room.floor", i)));
      }
      double area2 = 0;
      for (std::size_t i = 0; i < room.floor_ft.size(); ++i) {
        const Vec2 p = room.floor_ft[i], q = room.floor_ft[(i + 1) % room.floor_ft.size()];
        area2 += p.x * q.y - q.x * p.y;
      }
      if (std::abs(area2) < 1.0) {
        r_.fail(SceneErrorKind::out_of_range, t.get("floor"), "room.floor",
                "degenerate floor polygon (area < 0.5 sq ft)");
      }
    }
    room.wall_height_ft =
        r_.length_in(r_.require(t, key, "wall_height"), "room.wall_height", 4.0, 40.0);
    room.wall = make_surface(185, TextureKind::speckle, 0.3, 0.08);
    room.wall.split_ft = 0.33;
    room.wall.grey2 = 70;
    room.floor = make_surface(120, TextureKind::tiles, 1.0, 0.15);
    room.ceiling = make_surface(200, TextureKind::tiles, 2.0, 0.1);
    if (const auto* v = t.get("wall")) room.wall = read_surface(*v, "room.wall", room.wall);
    if (const auto* v = t.get("floor_surface")) {
      room.floor = read_surface(*v, "room.floor_surface", room.floor);
    }
    if (const auto* v = t.get("ceiling"))
      room.ceiling = read_surface(*v, "room.ceiling", room.ceiling);
    if (const auto* v = t.get("floor_reflectance")) {
      room.floor_reflectance = r_.number_in(*v, "room.floor_reflectance", 0, 0.9);
    }
    if (const auto* v = t.get("door")) {
      const auto& a = r_.as_table_array(*v, "room.door");
      for (std::size_t i = 0; i < a.size(); ++i) {
        scene.doors.push_back(read_door(*a[i].as_table(), Reader::index("room.door", i), room));
      }
    }
    if (const auto* v = t.get("window")) {
      const auto& a = r_.as_table_array(*v, "room.window");
      for (std::size_t i = 0; i < a.size(); ++i) {
        scene.windows.push_back(
            read_window(*a[i].as_table(), Reader::index("room.window", i), room));
      }
    }
    if (const auto* v = t.get("furniture")) {
      const auto& a = r_.as_table_array(*v, "room.furniture");
      for (std::size_t i = 0; i < a.size(); ++i) {
        scene.furniture.push_back(
            read_furniture(*a[i].as_table(), Reader::index("room.furniture", i)));
      }
    }
  }

  /// Wall index and position along it, checked against the wall's length.
  void read_wall_span(const toml::table& t, const std::string& key, const Room& room, int& wall,
                      double& offset, double width) const {
    const int n = static_cast<int>(room.floor_ft.size());
    wall = r_.integer_in(r_.require(t, key, "wall"), Reader::join(key, "wall"), 0, n - 1);
    offset = r_.length_in(r_.require(t, key, "offset"), Reader::join(key, "offset"), 0, 1000);
    const Vec2 a = room.floor_ft[static_cast<std::size_t>(wall)];
    const Vec2 b = room.floor_ft[static_cast<std::size_t>((wall + 1) % n)];
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    if (offset + width > len + 1e-6) {
      std::ostringstream s;
      s << "offset + width = " << offset + width << " ft exceeds the wall's length " << len
        << " ft";
      r_.fail(SceneErrorKind::outside_room, t.get("offset"), Reader::join(key, "offset"), s.str());
    }
  }

  Door read_door(const toml::table& t, const std::string& key, const Room& room) const {
    r_.check_keys(t, key,
                  {"id", "wall", "offset", "width", "height", "open", "swing_deg", "hinge",
                   "frame_width", "leads_to", "leaf", "frame", "beyond"});
    Door d;
    d.where = {r_.file(), static_cast<int>(t.source().begin.line), key};
    d.id = r_.string(r_.require(t, key, "id"), Reader::join(key, "id"));
    if (const auto* v = t.get("width"))
      d.width_ft = r_.length_in(*v, Reader::join(key, "width"), 1, 20);
    if (const auto* v = t.get("height")) {
      d.height_ft = r_.length_in(*v, Reader::join(key, "height"), 3, room.wall_height_ft);
    }
    read_wall_span(t, key, room, d.wall, d.offset_ft, d.width_ft);
    if (const auto* v = t.get("open")) d.open = r_.boolean(*v, Reader::join(key, "open"));
    if (const auto* v = t.get("swing_deg")) {
      d.swing_rad = r_.number_in(*v, Reader::join(key, "swing_deg"), 0, 180) * kDegToRad;
    }
    if (const auto* v = t.get("hinge")) {
      d.hinge_at_start = r_.enumeration(*v, Reader::join(key, "hinge"),
                                        {std::pair<std::string_view, bool>{"start", true},
                                         std::pair<std::string_view, bool>{"end", false}});
    }
    if (const auto* v = t.get("frame_width")) {
      d.frame_width_ft = r_.length_in(*v, Reader::join(key, "frame_width"), 0, 1);
    }
    if (const auto* v = t.get("leads_to"))
      d.leads_to = r_.string(*v, Reader::join(key, "leads_to"));
    d.leaf = make_surface(120, TextureKind::grain, 0.3, 0.15);
    d.frame = make_surface(60, TextureKind::speckle, 0.05, 0.1);
    d.beyond = make_surface(95, TextureKind::speckle, 0.4, 0.25);
    if (const auto* v = t.get("leaf")) d.leaf = read_surface(*v, Reader::join(key, "leaf"), d.leaf);
    if (const auto* v = t.get("frame"))
      d.frame = read_surface(*v, Reader::join(key, "frame"), d.frame);
    if (const auto* v = t.get("beyond")) {
      d.beyond = read_surface(*v, Reader::join(key, "beyond"), d.beyond);
    }
    return d;
  }

  Window read_window(const toml::table& t, const std::string& key, const Room& room) const {
    r_.check_keys(
        t, key,
        {"id", "wall", "offset", "width", "sill", "height", "frame_width", "glass", "frame"});
    Window w;
    w.where = {r_.file(), static_cast<int>(t.source().begin.line), key};
    w.id = r_.string(r_.require(t, key, "id"), Reader::join(key, "id"));
    if (const auto* v = t.get("width"))
      w.width_ft = r_.length_in(*v, Reader::join(key, "width"), 0.5, 100);
    read_wall_span(t, key, room, w.wall, w.offset_ft, w.width_ft);
    if (const auto* v = t.get("sill"))
      w.sill_ft = r_.length_in(*v, Reader::join(key, "sill"), 0, 40);
    if (const auto* v = t.get("height")) {
      w.height_ft = r_.length_in(*v, Reader::join(key, "height"), 0.5, 40);
    }
    if (w.sill_ft + w.height_ft > room.wall_height_ft + 1e-6) {
      r_.fail(SceneErrorKind::outside_room, t.get("height") ? t.get("height") : &t,
              Reader::join(key, "height"), "sill + height exceeds the wall height");
    }
    if (const auto* v = t.get("frame_width")) {
      w.frame_width_ft = r_.length_in(*v, Reader::join(key, "frame_width"), 0, 1);
    }
    w.glass = make_surface(225, TextureKind::mullions, 1.5, 0.6);
    w.glass.emissive = true;
    w.frame = make_surface(200, TextureKind::none, 0.1, 0.0);
    if (const auto* v = t.get("glass"))
      w.glass = read_surface(*v, Reader::join(key, "glass"), w.glass);
    if (const auto* v = t.get("frame"))
      w.frame = read_surface(*v, Reader::join(key, "frame"), w.frame);
    return w;
  }

  Furniture read_furniture(const toml::table& t, const std::string& key) const {
    r_.check_keys(t, key,
                  {"id", "kind", "mobility", "shape", "center", "size", "diameter", "height",
                   "facing_deg", "elevation", "surface", "front", "top"});
    Furniture f;
    f.where = {r_.file(), static_cast<int>(t.source().begin.line), key};
    f.id = r_.string(r_.require(t, key, "id"), Reader::join(key, "id"));
    f.kind = r_.enumeration(r_.require(t, key, "kind"), Reader::join(key, "kind"), kKindNames);
    const KindDefaults d = defaults_for(f.kind);
    f.mobility = d.mobility;
    f.elevation_ft = d.elevation_ft;
    f.shape = (f.kind == FurnitureKind::pipe || f.kind == FurnitureKind::pole) ? Shape::cylinder
                                                                               : Shape::box;
    if (const auto* v = t.get("mobility")) {
      f.mobility = r_.enumeration(*v, Reader::join(key, "mobility"), kMobilityNames);
    }
    if (const auto* v = t.get("shape")) {
      f.shape = r_.enumeration(*v, Reader::join(key, "shape"),
                               {std::pair<std::string_view, Shape>{"box", Shape::box},
                                std::pair<std::string_view, Shape>{"cylinder", Shape::cylinder}});
    }
    f.center_ft = r_.point(r_.require(t, key, "center"), Reader::join(key, "center"));
    if (f.shape == Shape::box) {
      if (t.get("diameter")) {
        r_.fail(SceneErrorKind::unknown_key, t.get("diameter"), Reader::join(key, "diameter"),
                "'diameter' is for cylinders (pipes, poles); boxes take 'size'");
      }
      const auto v =
          r_.lengths(r_.require(t, key, "size"), Reader::join(key, "size"), 3, 0.005, 100);
      f.size_ft = {v[0], v[1], v[2]};
    } else {
      if (t.get("size")) {
        r_.fail(SceneErrorKind::unknown_key, t.get("size"), Reader::join(key, "size"),
                "cylinders take 'diameter' and 'height', not 'size'");
      }
      const double dia =
          r_.length_in(r_.require(t, key, "diameter"), Reader::join(key, "diameter"), 0.01, 20);
      const double h =
          r_.length_in(r_.require(t, key, "height"), Reader::join(key, "height"), 0.01, 100);
      f.size_ft = {dia, dia, h};
    }
    if (f.shape == Shape::box && t.get("height")) {
      r_.fail(SceneErrorKind::unknown_key, t.get("height"), Reader::join(key, "height"),
              "boxes give their height as size[2]");
    }
    if (const auto* v = t.get("facing_deg")) {
      f.facing_rad = r_.number_in(*v, Reader::join(key, "facing_deg"), -360, 360) * kDegToRad;
    }
    if (const auto* v = t.get("elevation")) {
      f.elevation_ft = r_.length_in(*v, Reader::join(key, "elevation"), 0, 100);
    }
    f.surface = d.surface;
    if (const auto* v = t.get("surface")) {
      f.surface = read_surface(*v, Reader::join(key, "surface"), d.surface);
      f.front = f.surface;
      f.top = f.surface;
      if (f.kind == FurnitureKind::bookcase || f.kind == FurnitureKind::desk ||
          f.kind == FurnitureKind::table || f.kind == FurnitureKind::cabinet) {
        f.front = d.front;
        f.top = d.top;
      }
    } else {
      f.front = d.front;
      f.top = d.top;
    }
    if (const auto* v = t.get("front"))
      f.front = read_surface(*v, Reader::join(key, "front"), f.front);
    if (const auto* v = t.get("top")) f.top = read_surface(*v, Reader::join(key, "top"), f.top);
    return f;
  }

  void read_lighting(const toml::table& t, Lighting& lighting) const {
    r_.check_keys(t, "lighting", {"ambient", "light"});
    if (const auto* v = t.get("ambient"))
      lighting.ambient = r_.number_in(*v, "lighting.ambient", 0, 2);
    if (const auto* v = t.get("light")) {
      const auto& a = r_.as_table_array(*v, "lighting.light");
      for (std::size_t i = 0; i < a.size(); ++i) {
        const auto& lt = *a[i].as_table();
        const std::string key = Reader::index("lighting.light", i);
        r_.check_keys(lt, key, {"kind", "position", "size", "power"});
        Light l;
        l.kind = r_.enumeration(r_.require(lt, key, "kind"), Reader::join(key, "kind"),
                                {std::pair<std::string_view, LightKind>{"point", LightKind::point},
                                 std::pair<std::string_view, LightKind>{"area", LightKind::area}});
        const auto p = r_.lengths(r_.require(lt, key, "position"), Reader::join(key, "position"), 3,
                                  -1000, 1000);
        l.position_ft = {p[0], p[1], p[2]};
        if (l.kind == LightKind::area) {
          const auto s =
              r_.lengths(r_.require(lt, key, "size"), Reader::join(key, "size"), 2, 0.1, 50);
          l.size_ft = {s[0], s[1]};
        } else if (lt.get("size")) {
          r_.fail(SceneErrorKind::unknown_key, lt.get("size"), Reader::join(key, "size"),
                  "point lights have no size");
        }
        if (const auto* pw = lt.get("power"))
          l.power = r_.number_in(*pw, Reader::join(key, "power"), 0, 1e4);
        lighting.lights.push_back(l);
      }
    }
  }

  Visit read_visit(const toml::table& t, const std::string& key) const {
    r_.check_keys(
        t, key, {"label", "date", "position", "heading_deg", "move", "add", "remove", "ephemeral"});
    Visit v;
    v.where = {r_.file(), static_cast<int>(t.source().begin.line), key};
    if (const auto* n = t.get("label")) v.label = r_.string(*n, Reader::join(key, "label"));
    if (const auto* n = t.get("date")) v.date = r_.string(*n, Reader::join(key, "date"));
    v.pose.position_ft = r_.point(r_.require(t, key, "position"), Reader::join(key, "position"));
    v.pose.heading_rad = r_.number_in(r_.require(t, key, "heading_deg"),
                                      Reader::join(key, "heading_deg"), -360, 360) *
                         kDegToRad;
    if (const auto* n = t.get("move")) {
      const std::string mk = Reader::join(key, "move");
      const auto& a = r_.as_table_array(*n, mk);
      for (std::size_t i = 0; i < a.size(); ++i) {
        const auto& mt = *a[i].as_table();
        const std::string k = Reader::index(mk, i);
        r_.check_keys(mt, k, {"id", "center", "by", "facing_deg"});
        Move m;
        m.where = {r_.file(), static_cast<int>(mt.source().begin.line), k};
        m.id = r_.string(r_.require(mt, k, "id"), Reader::join(k, "id"));
        if (const auto* c = mt.get("center")) m.center_ft = r_.point(*c, Reader::join(k, "center"));
        if (const auto* c = mt.get("by")) m.by_ft = r_.point(*c, Reader::join(k, "by"));
        if (const auto* c = mt.get("facing_deg")) {
          m.facing_rad = r_.number_in(*c, Reader::join(k, "facing_deg"), -360, 360) * kDegToRad;
        }
        if (m.center_ft && m.by_ft) {
          r_.fail(SceneErrorKind::bad_value, &mt, k, "give 'center' or 'by', not both");
        }
        if (!m.center_ft && !m.by_ft && !m.facing_rad) {
          r_.fail(SceneErrorKind::missing_key, &mt, Reader::join(k, "center"),
                  "a move needs 'center', 'by' or 'facing_deg'");
        }
        v.moves.push_back(std::move(m));
      }
    }
    if (const auto* n = t.get("add")) {
      const std::string ak = Reader::join(key, "add");
      const auto& a = r_.as_table_array(*n, ak);
      for (std::size_t i = 0; i < a.size(); ++i) {
        v.adds.push_back(read_furniture(*a[i].as_table(), Reader::index(ak, i)));
      }
    }
    if (const auto* n = t.get("ephemeral")) {
      const std::string ek = Reader::join(key, "ephemeral");
      const auto& a = r_.as_table_array(*n, ek);
      for (std::size_t i = 0; i < a.size(); ++i) {
        v.ephemeral.push_back(read_furniture(*a[i].as_table(), Reader::index(ek, i)));
      }
    }
    if (const auto* n = t.get("remove")) {
      const std::string rk = Reader::join(key, "remove");
      const auto& a = r_.as_array(*n, rk);
      for (std::size_t i = 0; i < a.size(); ++i)
        v.removes.push_back(r_.string(a[i], Reader::index(rk, i)));
    }
    return v;
  }

  void check_inside(const Room& room, const Furniture& f) const {
    constexpr double kTol = 0.02;
    for (const Vec2 c : footprint(f)) {
      if (!inside_polygon(room.floor_ft, c, kTol)) {
        std::ostringstream s;
        s << "object '" << f.id << "' is outside the room: footprint corner (" << c.x << ", " << c.y
          << ") ft is not on the floor polygon";
        r_.fail_at(SceneErrorKind::outside_room, f.where.line,
                   f.where.key + (f.where.key.find(".move[") != std::string::npos ? "" : ".center"),
                   s.str());
      }
    }
    if (f.elevation_ft + f.size_ft.z > room.wall_height_ft + kTol) {
      r_.fail_at(SceneErrorKind::outside_room, f.where.line, f.where.key + ".size",
                 "object '" + f.id + "' reaches above the ceiling");
    }
  }

  void validate(const Scene& scene) const {
    std::set<std::string> ids;
    for (const auto& f : scene.furniture) {
      if (!ids.insert(f.id).second) {
        r_.fail_at(SceneErrorKind::bad_reference, f.where.line, f.where.key + ".id",
                   "duplicate object id '" + f.id + "'");
      }
      check_inside(scene.room, f);
    }
    for (const auto& v : scene.visits) {
      for (const auto& f : v.adds) {
        if (!ids.insert(f.id).second) {
          r_.fail_at(SceneErrorKind::bad_reference, f.where.line, f.where.key + ".id",
                     "duplicate object id '" + f.id + "'");
        }
        check_inside(scene.room, f);
      }
      for (const auto& f : v.ephemeral) check_inside(scene.room, f);
    }
    for (std::size_t i = 0; i < scene.visits.size(); ++i) {
      const Visit& visit = scene.visits[i];
      auto state = scene_for_visit(scene, static_cast<int>(i) + 1);
      if (!state) throw LoadFailure{state.error()};
      for (const auto& f : state->furniture) check_inside(scene.room, f);
      const Vec2 p = visit.pose.position_ft;
      const std::string pk = visit.where.key + ".position";
      if (!inside_polygon(scene.room.floor_ft, p) ||
          distance_to_boundary(scene.room.floor_ft, p) < 1.5) {
        r_.fail_at(SceneErrorKind::pose_too_close, visit.where.line, pk,
                   "visit pose must be inside the room and at least 1.5 ft from the walls");
      }
      for (const auto& f : state->furniture) {
        if (f.kind == FurnitureKind::shadow) continue;
        const double dist = distance_to_footprint(f, p);
        if (dist < kMinPoseClearanceFt) {
          std::ostringstream s;
          s << "visit pose is " << dist << " ft from '" << f.id << "' (minimum "
            << kMinPoseClearanceFt << " ft)";
          r_.fail_at(SceneErrorKind::pose_too_close, visit.where.line, pk, s.str());
        }
      }
    }
  }

  Reader r_;
  const toml::table* named_surfaces_ = nullptr;
};

}  // namespace

std::string_view to_string(SceneErrorKind kind) noexcept {
  switch (kind) {
    case SceneErrorKind::io: return "io";
    case SceneErrorKind::syntax: return "syntax";
    case SceneErrorKind::unknown_key: return "unknown_key";
    case SceneErrorKind::wrong_type: return "wrong_type";
    case SceneErrorKind::missing_key: return "missing_key";
    case SceneErrorKind::bad_value: return "bad_value";
    case SceneErrorKind::out_of_range: return "out_of_range";
    case SceneErrorKind::outside_room: return "outside_room";
    case SceneErrorKind::bad_reference: return "bad_reference";
    case SceneErrorKind::pose_too_close: return "pose_too_close";
  }
  return "unknown";
}

std::string SceneError::describe() const {
  // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on "..." + std::string chains.
  std::string s = file;
  if (line > 0) s.append(":").append(std::to_string(line));
  s.append(": ");
  if (!key.empty()) s.append(key).append(": ");
  s.append(to_string(kind)).append(": ").append(message);
  return s;
}

SceneResult<Scene> parse_scene(std::string_view toml_text, std::string_view source_name) {
  const std::string file(source_name);
  toml::table root;
  try {
    root = toml::parse(toml_text, source_name);
  } catch (const toml::parse_error& e) {
    return std::unexpected(SceneError{SceneErrorKind::syntax, file,
                                      static_cast<int>(e.source().begin.line), "",
                                      std::string(e.description())});
  }
  try {
    return SceneLoader(file).load(root);
  } catch (const LoadFailure& failure) {
    return std::unexpected(failure.error);
  }
}

SceneResult<Scene> load_scene(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return std::unexpected(
        SceneError{SceneErrorKind::io, path.string(), 0, "", "cannot open the scene file"});
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) {
    return std::unexpected(
        SceneError{SceneErrorKind::io, path.string(), 0, "", "error reading the scene file"});
  }
  return parse_scene(text.str(), path.string());
}

}  // namespace marvel::sim::world
