// The stereo matcher on the real Middlebury v2 pairs: bad-1.0, bad-2.0 and density on edgels.
#include <catch2/catch.hpp>

#include <cstdio>
#include <vector>

#include "marvel/core/stereo/matcher.hpp"
#include "middlebury_support.hpp"

using namespace marvel::core;
using namespace marvel::core::stereo;
using namespace marvel::test::stereo;

TEST_CASE("Middlebury tsukuba, venus and teddy: accuracy and density of matched edgels") {
  static StereoWorkspace<profiles::vga_640x480> ws;
  std::vector<MatchedEdgel> storage(profiles::vga_640x480.max_matches);
  for (const MiddleburyScene& scene : kMiddleburyScenes) {
    auto pair = load_middlebury(scene);
    if (!pair) {
      WARN("Middlebury data missing for " << scene.name);
      continue;
    }
    MatchParams m;
    m.min_disparity_px = 0.0f;
    m.max_disparity_px = scene.max_disparity_px;
    m.vertical_tolerance_px = 0;  // rectified with equal centres
    const StereoMatcher matcher(EdgeParams{}, m);
    Bounded<MatchedEdgel> out(storage);
    auto st = matcher.run(pair->left.view(), pair->right.view(), ws, out);
    REQUIRE(st.has_value());
    const MiddleburyScore sc = score_middlebury(*pair, scene, out, ws.left_points(2));
    std::printf(
        "middlebury %-8s matched %6u evaluated %6zu  bad-1.0 %5.2f%%  bad-2.0 %5.2f%%  "
        "density %5.1f%%\n",
        scene.name, st->matched, sc.evaluated, sc.bad1_pct(), sc.bad2_pct(), sc.density_pct());
    CAPTURE(scene.name, sc.evaluated, sc.bad1_pct(), sc.bad2_pct(), sc.density_pct());
    REQUIRE(st->output_dropped == 0u);
    REQUIRE(sc.evaluated > 1000u);
    REQUIRE(sc.bad1_pct() < scene.max_bad1_pct);
    REQUIRE(sc.bad2_pct() < scene.max_bad2_pct);
    REQUIRE(sc.density_pct() > scene.min_density_pct);
  }
}
