// Benchmark of the stereo stage: ms per 288x227 pair (edges, matching) and per Middlebury pair.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <vector>

#include "marvel/core/stereo/matcher.hpp"
#include "middlebury_support.hpp"
#include "stereo_test_support.hpp"

using namespace marvel::core;
using namespace marvel::core::stereo;
using namespace marvel::test::stereo;

namespace {

double now_ms() {
  using clock = std::chrono::steady_clock;
  return std::chrono::duration<double, std::milli>(clock::now().time_since_epoch()).count();
}

/// Edge stage alone (both images, every channel, as the matcher runs it), ms.
double time_edges(const EdgeParams& ep, ConstImageU8 l, ConstImageU8 r,
                  const StereoWorkspaceView& v) {
  const EdgeDetector det(ep);
  const double t0 = now_ms();
  for (std::uint32_t s = 0; s < ep.scale_count; ++s) {
    Bounded<EdgePoint> pts(v.points[s]);
    Bounded<EdgeContour> cons(v.contours[s]);
    (void)det.run(l, s, v.edge, v.left_maps, &pts, &cons);
    (void)det.run(r, s, v.edge, v.right_maps, nullptr, nullptr);
  }
  return now_ms() - t0;
}

template <const CapacityProfile& P>
void bench_pair(const char* name, ConstImageU8 l, ConstImageU8 r, const MatchParams& mp, int runs,
                StereoWorkspace<P>& ws, std::vector<MatchedEdgel>& storage) {
  const EdgeParams ep;
  const StereoMatcher matcher(ep, mp);
  std::vector<double> total, edges;
  MatchStats last{};
  for (int i = 0; i < runs + 1; ++i) {
    Bounded<MatchedEdgel> out(storage);
    const double t0 = now_ms();
    auto st = matcher.run(l, r, ws, out);
    const double t1 = now_ms();
    const double e = time_edges(ep, l, r, ws.view());
    if (!st) {
      std::printf("%s: error %d\n", name, static_cast<int>(st.error()));
      return;
    }
    last = *st;
    if (i == 0) continue;  // warm-up
    total.push_back(t1 - t0);
    edges.push_back(e);
  }
  std::sort(total.begin(), total.end());
  std::sort(edges.begin(), edges.end());
  const double t_med = total[total.size() / 2];
  const double e_med = edges[edges.size() / 2];
  std::printf(
      "%-22s %4dx%-4d  total %7.2f ms (min %6.2f)  edges %6.2f ms  matching %6.2f ms  "
      "matched %6u  runs %d\n",
      name, l.width(), l.height(), t_med, total.front(), e_med, t_med - e_med, last.matched, runs);
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 20;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--quick") == 0) runs = 2;
    if (std::strcmp(argv[i], "--runs") == 0 && i + 1 < argc)
      runs = std::max(1, std::atoi(argv[++i]));
  }
  static StereoWorkspace<profiles::thesis_288x227> ws_thesis;
  static StereoWorkspace<profiles::vga_640x480> ws_vga;
  std::vector<MatchedEdgel> storage(profiles::vga_640x480.max_matches);
  std::printf("bench_stereo: median of %d runs per pair (one core)\n", runs);
  {
    const SyntheticPair pair = render_layers(
        288, 227, {Surface{-100, 400, 4.0, 0.02, 7}, Surface{100, 190, 14.0, 0.0, 8}});
    MatchParams mp;  // thesis defaults: 0..64 px
    bench_pair("synthetic thesis 0..64", pair.left.view(), pair.right.view(), mp, runs, ws_thesis,
               storage);
    mp.max_disparity_px = 24.0f;
    bench_pair("synthetic thesis 0..24", pair.left.view(), pair.right.view(), mp, runs, ws_thesis,
               storage);
  }
  for (const MiddleburyScene& scene : kMiddleburyScenes) {
    auto pair = load_middlebury(scene);
    if (!pair) {
      std::printf("%s: data missing\n", scene.name);
      continue;
    }
    MatchParams mp;
    mp.max_disparity_px = scene.max_disparity_px;
    mp.vertical_tolerance_px = 0;
    bench_pair(scene.name, pair->left.view(), pair->right.view(), mp, runs, ws_vga, storage);
  }
  return 0;
}
