// Tests of the scene format: lengths, loader errors (file, line, key), visits, shipped scenes.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>

#include "marvel/sim/world/acquisition.hpp"
#include "marvel/sim/world/plan.hpp"
#include "marvel/sim/world/scene.hpp"

namespace world = marvel::sim::world;

namespace {

const std::string kScenes = std::string(MARVEL_SOURCE_DIR) + "/sim/scenes/";

/// A small valid scene; `furniture` is spliced into the room and `extra` appended.
std::string scene_text(const std::string& furniture, const std::string& extra = "") {
  return "[scene]\nid = \"t\"\n\n[room]\nsize = [20, \"12'6\\\"\"]\nwall_height = 9\n\n" +
         furniture + "\n" + extra + "\n[[visit]]\nposition = [10, 6]\nheading_deg = 90\n";
}

const std::string kDesk =
    "[[room.furniture]]\nid = \"desk\"\nkind = \"desk\"\ncenter = [3, 2]\nfacing_deg = 90\n"
    "size = [4, 2.5, 2.5]\n";

/// 1-based line of the first occurrence of `needle` in `text`.
int line_of(const std::string& text, const std::string& needle) {
  const auto pos = text.find(needle);
  REQUIRE(pos != std::string::npos);
  return 1 +
         static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(pos), '\n'));
}

world::SceneError expect_error(const std::string& text) {
  auto r = world::parse_scene(text, "bad.toml");
  REQUIRE_FALSE(r.has_value());
  INFO(r.error().describe());
  CHECK(r.error().file == "bad.toml");
  return r.error();
}

/// Independent distance from p to a box footprint given by its corners (convex, in order).
double distance_to_corners(const std::vector<world::Vec2>& c, world::Vec2 p) {
  bool inside = true;
  double best = 1e30;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const auto a = c[i], b = c[(i + 1) % c.size()];
    const double ex = b.x - a.x, ey = b.y - a.y;
    if (ex * (p.y - a.y) - ey * (p.x - a.x) < 0) inside = false;
    const double t =
        std::clamp(((p.x - a.x) * ex + (p.y - a.y) * ey) / (ex * ex + ey * ey), 0.0, 1.0);
    best = std::min(best, std::hypot(p.x - a.x - t * ex, p.y - a.y - t * ey));
  }
  return inside ? 0.0 : best;
}

}  // namespace

TEST_CASE("lengths parse as feet, feet-inches and fractional inches", "[unit][world][scene]") {
  CHECK(*world::parse_length_ft("17'8\"") == Approx(17.0 + 8.0 / 12));
  CHECK(*world::parse_length_ft("10' 5\"") == Approx(10.0 + 5.0 / 12));
  CHECK(*world::parse_length_ft("44 5/8\"") == Approx(44.625 / 12));
  CHECK(*world::parse_length_ft("3'") == Approx(3.0));
  CHECK(*world::parse_length_ft("6.5\"") == Approx(6.5 / 12));
  CHECK(*world::parse_length_ft("-0'3\"") == Approx(-0.25));
  CHECK(*world::parse_length_ft("12.25") == Approx(12.25));
  CHECK_FALSE(world::parse_length_ft("17'x").has_value());
  CHECK_FALSE(world::parse_length_ft("").has_value());
  CHECK_FALSE(world::parse_length_ft("5/0\"").has_value());
}

TEST_CASE("a valid scene loads into typed structs in feet and radians", "[unit][world][scene]") {
  auto r = world::parse_scene(scene_text(kDesk), "ok.toml");
  INFO((r ? std::string() : r.error().describe()));
  REQUIRE(r.has_value());
  CHECK(r->room.floor_ft.size() == 4);
  CHECK(r->room.floor_ft[2].y == Approx(12.5));
  REQUIRE(r->furniture.size() == 1);
  CHECK(r->furniture[0].facing_rad == Approx(M_PI / 2));
  CHECK(r->visits.size() == 1);
  CHECK(r->visits[0].pose.heading_rad == Approx(M_PI / 2));
}

TEST_CASE("scene errors name file, line and dotted key", "[unit][world][scene]") {
  SECTION("unknown key") {
    const std::string text = scene_text(kDesk + "colour = 3\n");
    const auto e = expect_error(text);
    CHECK(e.kind == world::SceneErrorKind::unknown_key);
    CHECK(e.key == "room.furniture[0].colour");
    CHECK(e.line == line_of(text, "colour"));
  }
  SECTION("wrong type") {
    std::string text = scene_text(kDesk);
    text.replace(text.find("wall_height = 9"), 15, "wall_height = true");
    const auto e = expect_error(text);
    CHECK(e.kind == world::SceneErrorKind::wrong_type);
    CHECK(e.key == "room.wall_height");
    CHECK(e.line == line_of(text, "wall_height"));
  }
  SECTION("a box outside the room") {
    const std::string desk2 =
        "[[room.furniture]]\nid = \"shelf\"\nkind = \"bookcase\"\ncenter = [19.8, 6]\n"
        "facing_deg = 180\nsize = [3, 1, 6]\n";
    const std::string text = scene_text(kDesk + "\n" + desk2);
    const auto e = expect_error(text);
    CHECK(e.kind == world::SceneErrorKind::outside_room);
    CHECK(e.key == "room.furniture[1].center");
    CHECK(e.line == line_of(text, "id = \"shelf\"") - 1);  // the [[room.furniture]] header
    CHECK(e.describe().find("bad.toml:") == 0);
  }
  SECTION("missing key") {
    std::string text = scene_text(kDesk);
    text.erase(text.find("size = [4, 2.5, 2.5]\n"), 21);
    const auto e = expect_error(text);
    CHECK(e.kind == world::SceneErrorKind::missing_key);
    CHECK(e.key == "room.furniture[0].size");
    CHECK(e.line == line_of(text, "[[room.furniture]]"));
  }
  SECTION("out of range") {
    const std::string text = scene_text(kDesk + "surface = { grey = 300 }\n");
    const auto e = expect_error(text);
    CHECK(e.kind == world::SceneErrorKind::out_of_range);
    CHECK(e.key == "room.furniture[0].surface.grey");
    CHECK(e.line == line_of(text, "grey = 300"));
  }
  SECTION("malformed length") {
    std::string text = scene_text(kDesk);
    text.replace(text.find("center = [3, 2]"), 15, "center = [\"3'x\", 2]");
    const auto e = expect_error(text);
    CHECK(e.kind == world::SceneErrorKind::bad_value);
    CHECK(e.key == "room.furniture[0].center[0]");
  }
  SECTION("a visit pose too close to furniture") {
    std::string text = scene_text(kDesk);
    text.replace(text.find("position = [10, 6]"), 18, "position = [3, 4.5]");
    const auto e = expect_error(text);
    CHECK(e.kind == world::SceneErrorKind::pose_too_close);
    CHECK(e.key == "visit[0].position");
    CHECK(e.line == line_of(text, "[[visit]]"));
  }
  SECTION("a move of an unknown object") {
    const std::string text = scene_text(kDesk) + "[[visit.move]]\nid = \"sofa\"\nby = [1, 0]\n";
    const auto e = expect_error(text);
    CHECK(e.kind == world::SceneErrorKind::bad_reference);
    CHECK(e.key == "visit[0].move[0].id");
  }
  SECTION("syntax error and missing file") {
    const auto e = expect_error("[scene\nid = 1\n");
    CHECK(e.kind == world::SceneErrorKind::syntax);
    CHECK(e.line == 1);
    auto r = world::load_scene(kScenes + "no-such-file.toml");
    REQUIRE_FALSE(r.has_value());
    CHECK(r.error().kind == world::SceneErrorKind::io);
  }
}

TEST_CASE("visit changes persist, ephemeral objects exist in one visit", "[unit][world][scene]") {
  const std::string text =
      scene_text(kDesk) +
      "[[visit.ephemeral]]\nid = \"bag\"\nkind = \"bag\"\ncenter = [15, 2]\nsize = [1, 1, 1]\n"
      "[[visit]]\nposition = [10, 7]\nheading_deg = 0\n"
      "[[visit.move]]\nid = \"desk\"\nby = [1, 0.5]\n"
      "[[visit]]\nposition = [11, 7]\nheading_deg = 0\nremove = [\"desk\"]\n";
  auto scene = world::parse_scene(text, "v.toml");
  INFO((scene ? std::string() : scene.error().describe()));
  REQUIRE(scene.has_value());
  auto v1 = world::scene_for_visit(*scene, 1);
  auto v2 = world::scene_for_visit(*scene, 2);
  auto v3 = world::scene_for_visit(*scene, 3);
  REQUIRE((v1 && v2 && v3));
  CHECK(v1->furniture.size() == 2);
  REQUIRE(v2->furniture.size() == 1);
  CHECK(v2->furniture[0].center_ft.x == Approx(4.0));
  CHECK(v2->pose.position_ft.y == Approx(7.0));
  CHECK(v3->furniture.empty());
  CHECK_FALSE(world::scene_for_visit(*scene, 4).has_value());
}

TEST_CASE("every shipped scene loads, visit poses keep 2 ft from furniture",
          "[unit][world][scene]") {
  const std::map<std::string, std::size_t> min_visits = {{"room913.toml", 12},
                                                         {"room914.toml", 12},
                                                         {"room915.toml", 12},
                                                         {"room9pr.toml", 1},
                                                         {"corridor9.toml", 1}};
  for (const auto& [file, visits] : min_visits) {
    INFO(file);
    auto scene = world::load_scene(kScenes + file);
    INFO((scene ? std::string() : scene.error().describe()));
    REQUIRE(scene.has_value());
    CHECK(scene->visits.size() >= visits);
    std::map<std::string, int> seen;
    for (int v = 1; v <= static_cast<int>(scene->visits.size()); ++v) {
      auto state = world::scene_for_visit(*scene, v);
      REQUIRE(state.has_value());
      const world::Vec2 p = state->pose.position_ft;
      CHECK(world::inside_polygon(state->room.floor_ft, p));
      for (const auto& f : state->furniture) {
        ++seen[f.id];
        if (f.kind == world::FurnitureKind::shadow) continue;
        const double d =
            f.shape == world::Shape::cylinder
                ? std::hypot(p.x - f.center_ft.x, p.y - f.center_ft.y) - f.size_ft.x / 2
                : distance_to_corners(world::footprint(f), p);
        INFO("visit " << v << " object " << f.id);
        CHECK(d >= 2.0);
      }
    }
    // Ephemeral things appear in single visits only.
    for (const auto& visit : scene->visits) {
      for (const auto& f : visit.ephemeral) CHECK(seen[f.id] == 1);
    }
  }
  // Room 914: the crate of Section 8.6 appears at visit 4 and is shifted into the corner at 9.
  auto room = world::load_scene(kScenes + "room914.toml");
  REQUIRE(room.has_value());
  auto crate_at = [&](int v) -> std::optional<world::Vec2> {
    auto s = world::scene_for_visit(*room, v);
    for (const auto& f : s->furniture) {
      if (f.kind == world::FurnitureKind::crate) return f.center_ft;
    }
    return std::nullopt;
  };
  for (int v = 1; v <= 3; ++v) CHECK_FALSE(crate_at(v).has_value());
  REQUIRE(crate_at(4).has_value());
  REQUIRE(crate_at(9).has_value());
  const auto a = *crate_at(8), b = *crate_at(9);
  CHECK(std::hypot(a.x - b.x, a.y - b.y) >= 1.5);
  // ... back into the south-east corner: closer to it than before.
  const world::Vec2 corner = room->room.floor_ft[1];
  CHECK(std::hypot(b.x - corner.x, b.y - corner.y) < std::hypot(a.x - corner.x, a.y - corner.y));
  // The three offices are almost the same size (17'8" by 10'5", 10'10", 10'11").
  for (const auto& [file, y_ft] : std::map<std::string, double>{{"room913.toml", 10 + 5 / 12.0},
                                                                {"room914.toml", 10 + 10 / 12.0},
                                                                {"room915.toml", 10 + 11 / 12.0}}) {
    auto s = world::load_scene(kScenes + file);
    REQUIRE(s.has_value());
    CHECK(s->room.floor_ft[2].x == Approx(17 + 8 / 12.0));
    CHECK(s->room.floor_ft[2].y == Approx(y_ft));
  }
}

TEST_CASE("acquisition plans: turntable within 2 deg, odometry reports differ from truth",
          "[unit][world][acquisition]") {
  const auto t = world::acquisition_plan(world::AcquisitionMode::turntable, 8, 3);
  REQUIRE(t.views.size() == 8);
  double max_err = 0;
  for (std::size_t k = 0; k < 8; ++k) {
    CHECK(t.views[k].commanded_deg == Approx(45.0 * static_cast<double>(k)));
    CHECK(t.views[k].reported_deg == Approx(t.views[k].commanded_deg));
    max_err = std::max(max_err, std::abs(t.views[k].true_deg - t.views[k].commanded_deg));
  }
  CHECK(max_err <= 2.0);
  CHECK(max_err > 0.0);
  const auto r = world::acquisition_plan(world::AcquisitionMode::robot_turn, 0, 3);
  REQUIRE(r.views.size() == 18);
  CHECK(r.step_deg == Approx(20.0));
  double diff = 0;
  for (const auto& v : r.views) diff = std::max(diff, std::abs(v.true_deg - v.reported_deg));
  CHECK(diff > 0.1);
  CHECK(diff < 20.0);
  const auto r2 = world::acquisition_plan(world::AcquisitionMode::robot_turn, 0, 3);
  CHECK(r2.views.back().true_deg == r.views.back().true_deg);
  const auto r3 = world::acquisition_plan(world::AcquisitionMode::robot_turn, 0, 4);
  CHECK(r3.views.back().true_deg != r.views.back().true_deg);
}

TEST_CASE("the plan SVG shows the room, its furniture and the visit poses", "[unit][world][plan]") {
  auto scene = world::load_scene(kScenes + "room914.toml");
  REQUIRE(scene.has_value());
  world::PlanOptions o;
  o.visit = 9;
  const std::string svg = world::draw_plan_svg(*scene, o);
  CHECK(svg.rfind("<svg", 0) == 0);
  CHECK(svg.find("</svg>") != std::string::npos);
  CHECK(svg.find(">crate<") != std::string::npos);
  CHECK(svg.find(">person-9<") != std::string::npos);
  CHECK(svg.find(">12</text>") != std::string::npos);  // the last visit's pose number
  o.visit = 1;
  CHECK(world::draw_plan_svg(*scene, o).find(">crate<") == std::string::npos);
}
