// Benchmark of the stereo stage: ms per pair (edges, matching) against OpenCV StereoBM and SGBM.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <functional>
#include <string>
#include <vector>

#include "fnv1a.hpp"
#include "marvel/core/stereo/matcher.hpp"
#include "marvel/sim/world/acquisition.hpp"
#include "marvel/sim/world/render.hpp"
#include "marvel/sim/world/scene.hpp"
#include "middlebury_support.hpp"
#include "opencv_reference.hpp"
#include "stereo_test_support.hpp"

using namespace marvel::core;
using namespace marvel::core::stereo;
using namespace marvel::test::stereo;
namespace world = marvel::sim::world;
namespace ref = marvel::tools::stereo;

namespace {

/// The VGA rig (f = 8.5 mm, 0.0124 mm pixels, 4 in baseline): 0..140 px is infinity to 0.5 m.
constexpr float kVgaMaxDisparity = 120.0f;

/// CPU time of this thread, ms: what one core spends, whatever else the machine runs (a wall
/// clock on a busy machine also counts the time other processes hold the core).
double now_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}

double median_ms(int runs, const std::function<void()>& f) {
  std::vector<double> t;
  f();  // warm-up
  for (int i = 0; i < runs; ++i) {
    const double t0 = now_ms();
    f();
    t.push_back(now_ms() - t0);
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

/// One 8-bit pair (packed) and the matcher parameters that fit its rig.
struct BenchPair {
  std::vector<std::uint8_t> left;
  std::vector<std::uint8_t> right;
  int width = 0;
  int height = 0;
  MatchParams match;
  [[nodiscard]] ConstImageU8 left_view() const {
    return ConstImageU8(left.data(), width, height, width);
  }
  [[nodiscard]] ConstImageU8 right_view() const {
    return ConstImageU8(right.data(), width, height, width);
  }
};

/// Medians over the runs of one pair, ms.
struct PairTimes {
  double edges = 0.0;
  double total = 0.0;
  double bm = 0.0;
  double sgbm = 0.0;
  std::uint32_t matched = 0;
  MatchStats stats{};
};

bool g_stats = false;  // --stats: per-channel counts of every pair

using marvel::test::Fnv1a;

/// --hash: one matcher run of a pair; prints fingerprints of the edge points (input of the
/// matcher) and of everything the matcher wrote (output edgels field by field, every channel's
/// stage marks and disparities, the counters), so two builds can be compared byte for byte.
template <const CapacityProfile& P>
void hash_pair(const char* name, const BenchPair& p, StereoWorkspace<P>& ws,
               std::vector<MatchedEdgel>& storage) {
  const StereoMatcher matcher(EdgeParams{}, p.match);
  Bounded<MatchedEdgel> out(storage);
  auto st = matcher.run(p.left_view(), p.right_view(), ws, out);
  if (!st) {
    std::printf("%s: matcher error\n", name);
    std::exit(1);
  }
  Fnv1a edges;
  Fnv1a match;
  for (std::size_t s = 0; s < st->scales; ++s) {
    for (const EdgePoint& e : ws.left_points(s)) {
      edges.add(e.x_px);
      edges.add(e.y_px);
      edges.add(e.sign);
      edges.add(e.contour);
      edges.add(e.x_pixel);
    }
    match.bytes(ws.stage_marks(s).data(), ws.stage_marks(s).size());
    match.bytes(ws.point_disparities(s).data(), ws.point_disparities(s).size_bytes());
    const ScaleMatchStats& c = st->scale[s];
    match.add(c.plane);
    const std::uint32_t counts[] = {
        c.right_dropped,    c.after_matching,           c.after_extension,   c.after_figural,
        c.after_gradient,   c.after_subsumption,        c.after_consistency, c.output,
        c.coarse_resolved,  c.coarse_rejected,          c.not_unique,        c.removed_recheck,
        c.skipped_contours, c.figural_continuity_length};
    match.bytes(counts, sizeof counts);
  }
  for (const MatchedEdgel& e : out.items()) {
    match.add(e.x_left_px);
    match.add(e.y_px);
    match.add(e.disparity_px);
    match.add(e.contour);
    match.add(e.sign);
    match.add(e.scale);
    match.add(e.interpolated);
  }
  std::printf("%-28s edges %016llx  matcher %016llx  matched %u\n", name,
              static_cast<unsigned long long>(edges.h), static_cast<unsigned long long>(match.h),
              st->matched);
}

/// Edge stage alone (both images, every channel, as the matcher runs it).
void run_edges(const EdgeParams& ep, float vertical_offset_px, ConstImageU8 l, ConstImageU8 r,
               const StereoWorkspaceView& v) {
  const EdgeDetector det(ep);
  const EdgeDetector right_det(right_image_edge_params(ep, vertical_offset_px));
  for (std::uint32_t s = 0; s < ep.scale_count; ++s) {
    Bounded<EdgePoint> pts(v.points[s]);
    Bounded<EdgeContour> cons(v.contours[s]);
    (void)det.run(l, s, v.edge, v.left_maps, &pts, &cons);
    (void)right_det.run(r, s, v.edge, v.right_maps, nullptr, nullptr);
  }
}

template <const CapacityProfile& P>
PairTimes time_pair(const BenchPair& p, int runs, StereoWorkspace<P>& ws,
                    std::vector<MatchedEdgel>& storage) {
  const EdgeParams ep;
  const StereoMatcher matcher(ep, p.match);
  PairTimes t;
  bool ok = true;
  t.total = median_ms(runs, [&] {
    Bounded<MatchedEdgel> out(storage);
    auto st = matcher.run(p.left_view(), p.right_view(), ws, out);
    ok = ok && st.has_value();
    if (st) {
      t.matched = st->matched;
      t.stats = *st;
    }
  });
  if (!ok) {
    std::printf("matcher error\n");
    std::exit(1);
  }
  t.edges = median_ms(runs, [&] {
    run_edges(ep, p.match.vertical_offset_px, p.left_view(), p.right_view(), ws.view());
  });
  const cv::Mat l = ref::opencv_view(p.left.data(), p.width, p.height);
  const cv::Mat r = ref::opencv_view(p.right.data(), p.width, p.height);
  cv::Mat disp;
  auto bm = ref::make_stereo_bm(p.match.max_disparity_px);
  auto sgbm = ref::make_stereo_sgbm(p.match.max_disparity_px);
  t.bm = median_ms(runs, [&] { bm->compute(l, r, disp); });
  t.sgbm = median_ms(runs, [&] { sgbm->compute(l, r, disp); });
  return t;
}

/// Times every pair of a set and prints the mean per pair and the ratios.
template <const CapacityProfile& P>
void bench_set(const char* name, const std::vector<BenchPair>& pairs, int runs,
               StereoWorkspace<P>& ws, std::vector<MatchedEdgel>& storage) {
  if (pairs.empty()) {
    std::printf("%-26s no pairs (data missing)\n", name);
    return;
  }
  PairTimes sum;
  for (const BenchPair& p : pairs) {
    const PairTimes t = time_pair(p, runs, ws, storage);
    if (g_stats) {
      for (std::uint32_t s = 0; s < t.stats.scales; ++s) {
        const ScaleMatchStats& c = t.stats.scale[s];
        std::printf(
            "  channel %u: left points %6u, right crossings %6u, plane candidates %7u, after "
            "thinning %7u, tracks %6u, contours %5u (skipped %5u), output %6u\n",
            s, c.left_edges.points, c.right_edges.positive + c.right_edges.negative,
            c.plane.candidates, c.plane.cells, c.plane.tracks, c.left_edges.contours,
            c.skipped_contours, c.output);
      }
    }
    sum.edges += t.edges;
    sum.total += t.total;
    sum.bm += t.bm;
    sum.sgbm += t.sgbm;
    sum.matched += t.matched;
  }
  const auto n = static_cast<double>(pairs.size());
  const double total = sum.total / n;
  const double edges = std::min(sum.edges / n, total);
  std::printf(
      "%-26s %3dx%-3d d 0..%-3.0f %2zu pairs  ours %6.2f ms (edges %6.2f, matching %6.2f)  "
      "BM %6.2f  SGBM %6.2f  ours/BM %5.2f  ours/SGBM %5.2f  matched/pair %6.0f\n",
      name, pairs.front().width, pairs.front().height, pairs.front().match.max_disparity_px,
      pairs.size(), total, edges, total - edges, sum.bm / n, sum.sgbm / n, total / (sum.bm / n),
      total / (sum.sgbm / n), static_cast<double>(sum.matched) / n);
}

/// The first `views` turntable views of visit 1 of `room`, rendered with `rig` (default options).
std::vector<BenchPair> rendered_pairs(const char* room, const StereoRig& rig, float max_disparity,
                                      int views) {
  std::vector<BenchPair> pairs;
  const std::string path = std::string(MARVEL_SOURCE_DIR) + "/sim/scenes/" + room + ".toml";
  auto scene = world::load_scene(path);
  if (!scene) return pairs;
  auto state = world::scene_for_visit(*scene, 1);
  if (!state) return pairs;
  const auto plan = world::acquisition_plan(world::AcquisitionMode::turntable, 8, 101u);
  const world::Pose visit_pose = state->pose;
  for (int k = 0; k < views && k < static_cast<int>(plan.views.size()); ++k) {
    auto v =
        world::render_view(*state, rig, world::RenderOptions{},
                           world::view_pose(visit_pose, plan.views[static_cast<std::size_t>(k)]),
                           7u + static_cast<std::uint64_t>(k));
    if (!v) continue;
    BenchPair p;
    p.width = v->left.width();
    p.height = v->left.height();
    p.left.assign(v->left.pixels().begin(), v->left.pixels().end());
    p.right.assign(v->right.pixels().begin(), v->right.pixels().end());
    p.match.min_disparity_px = 0.0f;
    p.match.max_disparity_px = max_disparity;
    p.match.vertical_offset_px = static_cast<float>(rig.right_centre.y_px - rig.left_centre.y_px);
    p.match.centre_offset_x_px = static_cast<float>(rig.right_centre.x_px - rig.left_centre.x_px);
    pairs.push_back(std::move(p));
  }
  return pairs;
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 11;
  int views = 8;
  bool only_thesis = false;
  bool hash = false;  // --hash: output fingerprints instead of times
  int profile = 0;    // --profile N: only our matcher on the thesis-rig pairs, N rounds (perf)
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--quick") == 0) {
      runs = 1;
      views = 1;
    }
    if (std::strcmp(argv[i], "--runs") == 0 && i + 1 < argc)
      runs = std::max(1, std::atoi(argv[++i]));
    if (std::strcmp(argv[i], "--views") == 0 && i + 1 < argc) {
      views = std::max(1, std::atoi(argv[++i]));
    }
    if (std::strcmp(argv[i], "--thesis-only") == 0) only_thesis = true;
    if (std::strcmp(argv[i], "--stats") == 0) g_stats = true;
    if (std::strcmp(argv[i], "--hash") == 0) hash = true;
    if (std::strcmp(argv[i], "--profile") == 0 && i + 1 < argc) {
      profile = std::max(1, std::atoi(argv[++i]));
    }
  }
  cv::setNumThreads(1);
  static StereoWorkspace<profiles::thesis_288x227> ws_thesis;
  static StereoWorkspace<profiles::vga_640x480> ws_vga;
  std::vector<MatchedEdgel> storage(profiles::vga_640x480.max_matches);
  if (profile > 0) {
    // Our matcher alone on the thesis-rig pairs (no OpenCV), `profile` rounds: for a sampling
    // profiler, and for quick comparisons of builds (median thread CPU ms per pair of a round,
    // the whole run and the edge stage alone).
    const std::vector<BenchPair> rooms =
        rendered_pairs("room914", world::thesis_rig(), 64.0f, views);
    std::uint64_t matched = 0;
    std::vector<double> run_ms;
    std::vector<double> edge_ms;
    for (int i = 0; i < profile; ++i) {
      double t0 = now_ms();
      for (const BenchPair& p : rooms) {
        const StereoMatcher matcher(EdgeParams{}, p.match);
        Bounded<MatchedEdgel> out(storage);
        if (auto st = matcher.run(p.left_view(), p.right_view(), ws_thesis, out)) {
          matched += st->matched;
        }
      }
      run_ms.push_back((now_ms() - t0) / static_cast<double>(rooms.size()));
      t0 = now_ms();
      for (const BenchPair& p : rooms) {
        run_edges(EdgeParams{}, p.match.vertical_offset_px, p.left_view(), p.right_view(),
                  ws_thesis.view());
      }
      edge_ms.push_back((now_ms() - t0) / static_cast<double>(rooms.size()));
    }
    std::sort(run_ms.begin(), run_ms.end());
    std::sort(edge_ms.begin(), edge_ms.end());
    const double run = run_ms[run_ms.size() / 2];
    const double edges = edge_ms[edge_ms.size() / 2];
    std::printf(
        "profile: %d rounds of %zu pairs, thread CPU ms per pair (median of the rounds): ours "
        "%.3f (edges %.3f, matching %.3f), %llu matched\n",
        profile, rooms.size(), run, edges, run - edges, static_cast<unsigned long long>(matched));
    return 0;
  }
  if (hash) {
    // The thesis-rig pairs of Room 914 and the Middlebury pairs, one matcher run each.
    const std::vector<BenchPair> rooms =
        rendered_pairs("room914", world::thesis_rig(), 64.0f, views);
    for (std::size_t k = 0; k < rooms.size(); ++k) {
      hash_pair(("room914 view " + std::to_string(k)).c_str(), rooms[k], ws_thesis, storage);
    }
    if (only_thesis) return 0;
    for (const MiddleburyScene& scene : kMiddleburyScenes) {
      if (auto pair = load_middlebury(scene)) {
        BenchPair p;
        p.width = pair->left.width();
        p.height = pair->left.height();
        p.left.assign(pair->left.pixels().begin(), pair->left.pixels().end());
        p.right.assign(pair->right.pixels().begin(), pair->right.pixels().end());
        p.match.max_disparity_px = scene.max_disparity_px;
        p.match.vertical_tolerance_px = 0;
        hash_pair((std::string("middlebury ") + scene.name).c_str(), p, ws_vga, storage);
      } else {
        std::printf("middlebury %s: data missing\n", scene.name);
      }
    }
    return 0;
  }
  std::printf(
      "bench_stereo: mean over pairs of the median of %d runs, thread CPU ms per pair, one core; "
      "ours = "
      "edges + matching (3 channels), ratios ours / OpenCV (< 1: ours faster)\n",
      runs);
  // The thesis rig, 0..64 px (infinity to about 0.5 m), rendered Room 914.
  const std::vector<BenchPair> thesis =
      rendered_pairs("room914", world::thesis_rig(), 64.0f, views);
  bench_set("room914 thesis rig", thesis, runs, ws_thesis, storage);
  if (only_thesis) return 0;
  {
    const SyntheticPair s = render_layers(
        288, 227, {Surface{-100, 400, 4.0, 0.02, 7}, Surface{100, 190, 14.0, 0.0, 8}});
    BenchPair p;
    p.width = 288;
    p.height = 227;
    p.left = s.left.pixels;
    p.right = s.right.pixels;
    p.match.max_disparity_px = 64.0f;
    bench_set("random dots (dense edges)", {p}, runs, ws_thesis, storage);
  }
  // The VGA rig, same field of view as the thesis rig.
  const std::vector<BenchPair> vga =
      rendered_pairs("room914", world::vga_rig(), kVgaMaxDisparity, std::max(1, views / 2));
  bench_set("room914 VGA rig", vga, runs, ws_vga, storage);
  for (const MiddleburyScene& scene : kMiddleburyScenes) {
    std::vector<BenchPair> mb;
    if (auto pair = load_middlebury(scene)) {
      BenchPair p;
      p.width = pair->left.width();
      p.height = pair->left.height();
      p.left.assign(pair->left.pixels().begin(), pair->left.pixels().end());
      p.right.assign(pair->right.pixels().begin(), pair->right.pixels().end());
      p.match.max_disparity_px = scene.max_disparity_px;
      p.match.vertical_tolerance_px = 0;
      mb.push_back(std::move(p));
    }
    bench_set((std::string("middlebury ") + scene.name).c_str(), mb, runs, ws_vga, storage);
  }
  return 0;
}
