// Tests of the stereo renderer: pole positions against Eq. 2.1-2.3, ground-truth disparity
// against block matching of the rendered pair, determinism.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "marvel/sim/world/acquisition.hpp"
#include "marvel/sim/world/render.hpp"
#include "marvel/sim/world/scene.hpp"

namespace world = marvel::sim::world;

namespace {

constexpr double kMmPerFt = 304.8;

/// A large, evenly lit, untextured room with one thin dark pole at (x_ft, y_ft).
world::SceneState pole_scene(double x_ft, double y_ft) {
  std::ostringstream t;
  t << "[scene]\nid = \"pole\"\n[room]\nsize = [80, 80]\nwall_height = 10\n"
    << "wall = { grey = 200, texture = \"none\", split = 0 }\n"
    << "floor_surface = { grey = 200, texture = \"none\" }\n"
    << "ceiling = { grey = 200, texture = \"none\" }\n"
    << "[[room.furniture]]\nid = \"pole\"\nkind = \"pole\"\ncenter = [" << x_ft << ", " << y_ft
    << "]\ndiameter = \"0'2\\\"\"\nheight = 10\nsurface = { grey = 20, texture = \"none\" }\n"
    << "[lighting]\nambient = 1.0\n"
    << "[[visit]]\nposition = [40, 5]\nheading_deg = 90\n";
  auto scene = world::parse_scene(t.str(), "pole.toml");
  INFO((scene ? std::string() : scene.error().describe()));
  REQUIRE(scene.has_value());
  auto state = world::scene_for_visit(*scene, 1);
  REQUIRE(state.has_value());
  return *state;
}

/// Centroid of darkness (background minus intensity) around the darkest pixel of row y.
double dark_centroid(const marvel::imageio::Image8& img, int y) {
  int darkest = 0;
  for (int x = 0; x < img.width(); ++x) {
    if (img(x, y) < img(darkest, y)) darkest = x;
  }
  std::vector<int> row;
  for (int x = 0; x < img.width(); ++x) row.push_back(img(x, y));
  std::nth_element(row.begin(), row.begin() + static_cast<long>(row.size() / 2), row.end());
  const double bg = row[row.size() / 2];
  double sum = 0, moment = 0;
  for (int x = std::max(0, darkest - 8); x <= std::min(img.width() - 1, darkest + 8); ++x) {
    const double d = std::max(0.0, bg - img(x, y));
    sum += d;
    moment += d * x;
  }
  REQUIRE(sum > 0);
  return moment / sum;
}

/// Right image resampled to the left image's rows: R'(x, y) = R(x, y + dy) (linear in y).
std::vector<float> shift_rows(const marvel::imageio::Image8& r, double dy) {
  std::vector<float> out(static_cast<std::size_t>(r.width() * r.height()));
  for (int y = 0; y < r.height(); ++y) {
    const double sy = std::clamp(y + dy, 0.0, r.height() - 1.0);
    const int y0 = static_cast<int>(std::floor(sy));
    const int y1 = std::min(y0 + 1, r.height() - 1);
    const double f = sy - y0;
    for (int x = 0; x < r.width(); ++x) {
      out[static_cast<std::size_t>(y * r.width() + x)] =
          static_cast<float>((1 - f) * r(x, y0) + f * r(x, y1));
    }
  }
  return out;
}

}  // namespace

TEST_CASE("a thin pole appears at the column and disparity of Eq. 2.1-2.3",
          "[unit][world][render]") {
  const auto rig = world::thesis_rig();
  world::RenderOptions options;
  options.noise_sigma = 0;
  const double f = rig.focal_length_mm, b = rig.baseline_mm, w = rig.pixel_width_mm;
  struct Case {
    double x_ft, y_ft;
  };
  // Rig at (40, 5) looking north (+y): rig x = room x - 40, rig y = room y - 5.
  for (const Case c :
       {Case{0, 10}, Case{0, 15}, Case{0, 20}, Case{3, 12}, Case{-4, 15}, Case{2.5, 20}}) {
    INFO("pole at x = " << c.x_ft << " ft, y = " << c.y_ft << " ft");
    const auto state = pole_scene(40 + c.x_ft, 5 + c.y_ft);
    auto view = world::render_view(state, rig, options, state.pose, 1);
    REQUIRE(view.has_value());
    const double X = c.x_ft * kMmPerFt, Y = c.y_ft * kMmPerFt;
    const double alpha = f * X / (w * Y);       // Eq. 2.2 solved for the left column
    const double beta = f * (X - b) / (w * Y);  // the right camera is b to the right
    const double expected_left = rig.left_centre.x_px + alpha;
    const double expected_right = rig.right_centre.x_px + beta;
    const int row = static_cast<int>(std::lround(rig.left_centre.y_px));
    const double left = dark_centroid(view->left, row);
    const double right = dark_centroid(view->right, row);
    CHECK(std::abs(left - expected_left) < 0.5);
    CHECK(std::abs(right - expected_right) < 0.5);
    const double disparity = (left - rig.left_centre.x_px) - (right - rig.right_centre.x_px);
    CHECK(std::abs(disparity - f * b / (w * Y)) < 0.5);  // Eq. 2.1
    // Ground truth at the pole agrees with Eq. 2.1, and the depth map with the distance.
    const int col = static_cast<int>(std::lround(expected_left));
    CHECK(view->disparity_px(col, row) == Approx(f * b / (w * Y)).epsilon(0.03));
    CHECK(view->depth_mm(col, row) == Approx(Y).epsilon(0.03));
    // Eq. 2.3: a row above the centre sees the pole at height z = h*gamma*d/f + h_c.
    const double z_top_mm = 10 * kMmPerFt;
    const double gamma_top = (z_top_mm - rig.camera_height_mm) * f / (rig.pixel_height_mm * Y);
    if (gamma_top < rig.left_centre.y_px) {
      // The pole's top edge (10 ft) shows where predicted: dark below, bright above.
      const int top_row = static_cast<int>(std::lround(rig.left_centre.y_px - gamma_top));
      CHECK(view->left(col, top_row + 2) < 100);
      CHECK(view->left(col, top_row - 2) > 150);
    }
  }
}

TEST_CASE("ground-truth disparity agrees with block matching of the rendered pair",
          "[unit][world][render]") {
  auto scene = world::load_scene(std::string(MARVEL_SOURCE_DIR) + "/sim/scenes/room914.toml");
  REQUIRE(scene.has_value());
  auto state = world::scene_for_visit(*scene, 1);
  REQUIRE(state.has_value());
  const auto rig = world::thesis_rig();
  const double dx0 = rig.left_centre.x_px - rig.right_centre.x_px;
  const double dy = rig.right_centre.y_px - rig.left_centre.y_px;
  int sampled = 0, good = 0;
  for (const double heading_deg : {180.0, 300.0, 45.0}) {
    world::Pose pose = state->pose;
    pose.heading_rad = heading_deg * std::numbers::pi / 180;
    auto view = world::render_view(*state, rig, world::RenderOptions{}, pose, 5);
    REQUIRE(view.has_value());
    const auto& L = view->left;
    const auto right = shift_rows(view->right, dy);
    const int W = L.width(), Hh = L.height(), r = 3;
    // The matcher's disparity search range, as a stereo system is configured for a room: the
    // view's nearest and farthest surfaces, 3 px of margin (shifts s = x_L - x_R = delta + dx0).
    float d_lo = 1e9f, d_hi = 0;
    for (const float d : view->disparity_px.pixels()) {
      d_lo = std::min(d_lo, d);
      d_hi = std::max(d_hi, d);
    }
    const int s_min = std::max(0, static_cast<int>(std::floor(d_lo + dx0)) - 3);
    const int s_max = static_cast<int>(std::ceil(d_hi + dx0)) + 3;
    auto R = [&](int x, int y) { return right[static_cast<std::size_t>(y * W + x)]; };
    for (int y = 10; y < Hh - 10; y += 6) {
      for (int x = 70; x < W - 10; x += 6) {
        // Skip windows that straddle a depth discontinuity, and untextured ones.
        bool mixed = false;
        double mean = 0, var = 0;
        for (int j = -r - 1; j <= r + 1; ++j) {
          for (int i = -r - 1; i <= r + 1; ++i) {
            mixed = mixed || view->mixed(x + i, y + j) != 0 || view->occluded(x + i, y + j) != 0;
          }
        }
        for (int j = -r; j <= r; ++j) {
          for (int i = -r; i <= r; ++i) mean += L(x + i, y + j);
        }
        mean /= 49;
        for (int j = -r; j <= r; ++j) {
          for (int i = -r; i <= r; ++i) var += (L(x + i, y + j) - mean) * (L(x + i, y + j) - mean);
        }
        // Horizontal texture: windows with only horizontal edges (shelf boards) are ambiguous
        // for any horizontal matcher (the aperture problem).
        double gx = 0;
        for (int j = -r; j <= r; ++j) {
          for (int i = -r; i < r; ++i) gx += std::abs(L(x + i + 1, y + j) - L(x + i, y + j));
        }
        gx /= 42;
        if (mixed || std::sqrt(var / 49) < 6.0 || gx < 6.0) continue;
        // Zero-mean SAD over 7x7 for shifts s = x_L - x_R in [s_min, s_max].
        double best = 1e30, best_s = -1;
        std::vector<double> cost(static_cast<std::size_t>(s_max) + 2, 1e30);
        for (int s = s_min; s <= s_max; ++s) {
          if (x - s - r < 0) break;
          double rmean = 0;
          for (int j = -r; j <= r; ++j) {
            for (int i = -r; i <= r; ++i) rmean += R(x - s + i, y + j);
          }
          rmean /= 49;
          double sad = 0;
          for (int j = -r; j <= r; ++j) {
            for (int i = -r; i <= r; ++i) {
              sad += std::abs((L(x + i, y + j) - mean) - (R(x - s + i, y + j) - rmean));
            }
          }
          cost[static_cast<std::size_t>(s)] = sad;
          if (sad < best) {
            best = sad;
            best_s = s;
          }
        }
        if (best_s < 0) continue;
        double sub = best_s;
        const auto bs = static_cast<std::size_t>(best_s);
        if (bs > 0 && cost[bs - 1] < 1e29 && cost[bs + 1] < 1e29) {
          const double c0 = cost[bs - 1], c1 = cost[bs], c2 = cost[bs + 1];
          const double den = c0 - 2 * c1 + c2;
          if (den > 0) sub += 0.5 * (c0 - c2) / den;
        }
        const double estimated = sub - dx0;  // delta = (x_L - cx_L) - (x_R - cx_R)
        ++sampled;
        if (std::abs(estimated - view->disparity_px(x, y)) <= 1.0) ++good;
      }
    }
  }
  INFO("good " << good << " of " << sampled);
  REQUIRE(sampled >= 300);
  CHECK(good >= 0.95 * sampled);
}

TEST_CASE("rendering is deterministic for a seed and seeds change only the noise",
          "[unit][world][render]") {
  auto scene = world::load_scene(std::string(MARVEL_SOURCE_DIR) + "/sim/scenes/room913.toml");
  REQUIRE(scene.has_value());
  auto state = world::scene_for_visit(*scene, 3);
  REQUIRE(state.has_value());
  // A small rig keeps this quick under the sanitizers.
  auto rig = world::thesis_rig();
  rig.image = {96, 76};
  rig.pixel_width_mm *= 3;
  rig.pixel_height_mm *= 3;
  rig.left_centre = {48, 38};
  rig.right_centre = {47, 37.5};
  const auto a = world::render_view(*state, rig, {}, state->pose, 11);
  const auto b = world::render_view(*state, rig, {}, state->pose, 11);
  const auto c = world::render_view(*state, rig, {}, state->pose, 12);
  REQUIRE((a && b && c));
  CHECK(a->left == b->left);
  CHECK(a->right == b->right);
  CHECK(a->disparity_px == b->disparity_px);
  CHECK_FALSE(a->left == c->left);
  CHECK_FALSE(a->right == c->right);
  CHECK(a->disparity_px == c->disparity_px);  // the world does not depend on the seed
  // The exposure difference: the right camera is darker on average.
  double sl = 0, sr = 0;
  for (const auto v : a->left.pixels()) sl += v;
  for (const auto v : a->right.pixels()) sr += v;
  CHECK(sr < sl);
  // Invalid inputs are errors, not crashes.
  world::RenderOptions bad;
  bad.oversample = 0;
  CHECK_FALSE(world::render_view(*state, rig, bad, state->pose, 1).has_value());
  auto bad_rig = rig;
  bad_rig.focal_length_mm = 0;
  CHECK_FALSE(world::render_view(*state, bad_rig, {}, state->pose, 1).has_value());
}

TEST_CASE("a visit renders one view per plan entry at the true angles", "[unit][world][render]") {
  auto scene = world::load_scene(std::string(MARVEL_SOURCE_DIR) + "/sim/scenes/room914.toml");
  REQUIRE(scene.has_value());
  auto state = world::scene_for_visit(*scene, 4);
  REQUIRE(state.has_value());
  auto rig = world::thesis_rig();
  rig.image = {72, 57};
  rig.pixel_width_mm *= 4;
  rig.pixel_height_mm *= 4;
  rig.left_centre = {36, 28};
  rig.right_centre = {35, 28};
  const auto plan = world::acquisition_plan(world::AcquisitionMode::robot_turn, 3, 2);
  auto views = world::render_visit(*state, rig, {}, plan, 9);
  REQUIRE(views.has_value());
  REQUIRE(views->size() == 3);
  for (std::size_t k = 0; k < 3; ++k) {
    CHECK((*views)[k].pose.heading_rad ==
          Approx(state->pose.heading_rad + plan.views[k].true_deg * std::numbers::pi / 180));
    CHECK((*views)[k].left.width() == 72);
  }
  CHECK_FALSE((*views)[0].left == (*views)[1].left);
}
