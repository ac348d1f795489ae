// marvel-stereo `eval`: Middlebury v2 accuracy, density and speed, ours vs OpenCV BM and SGBM.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "marvel/imageio/read.hpp"
#include "opencv_reference.hpp"
#include "stereo_tool.hpp"

namespace marvel::tools::stereo {

namespace {

namespace cs = core::stereo;

struct SceneInfo {
  const char* name;
  float max_disparity;  ///< Search range 0..max, px (as the core's Middlebury test).
  double truth_scale;   ///< Ground-truth PNG value per pixel of disparity.
};

constexpr SceneInfo kScenes[] = {
    {"tsukuba", 15.0f, 16.0},
    {"venus", 19.0f, 8.0},
    {"teddy", 59.0f, 4.0},
};

/// Error figures of one method at a set of pixels.
struct Score {
  std::size_t evaluated = 0;
  std::size_t bad1 = 0;
  std::size_t bad2 = 0;
  std::size_t invalid = 0;  ///< No disparity there (counted in bad1 and bad2 too).
  [[nodiscard]] double pct(std::size_t n) const {
    return evaluated ? 100.0 * static_cast<double>(n) / static_cast<double>(evaluated) : 0.0;
  }
};

struct Row {
  std::string scene;
  std::string method;
  Score at_edgels;  ///< At our matched edgels inside nonocc.
  Score dense;      ///< At every nonocc pixel with truth (OpenCV only).
  double density_pct = -1.0;
  double ms = 0.0;
  double ratio = 1.0;  ///< ms / ours.
};

double median_ms(int runs, const std::function<void()>& f) {
  std::vector<double> t;
  f();  // warm-up
  for (int i = 0; i < runs; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    t.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

void add(Score& s, double d, double truth, bool valid) {
  ++s.evaluated;
  if (!valid) {
    ++s.invalid;
    ++s.bad1;
    ++s.bad2;
    return;
  }
  const double e = std::fabs(d - truth);
  if (e > 1.0) ++s.bad1;
  if (e > 2.0) ++s.bad2;
}

std::string fmt(const char* f, double v) {
  std::array<char, 64> b{};
  std::snprintf(b.data(), b.size(), f, v);
  return b.data();
}

std::string table(const std::vector<Row>& rows, bool markdown) {
  std::ostringstream o;
  const char* hdr[] = {"scene",     "method",    "pixels",          "bad-1.0 %", "bad-2.0 %",
                       "invalid %", "density %", "dense bad-2.0 %", "ms/pair",   "x ours"};
  if (markdown) {
    o << "|";
    for (const char* h : hdr) o << " " << h << " |";
    o << "\n|";
    for (std::size_t i = 0; i < std::size(hdr); ++i) o << (i < 2 ? "---|" : "--:|");
    o << "\n";
  } else {
    char b[256];
    std::snprintf(b, sizeof b, "%-8s %-6s %7s %9s %9s %9s %9s %15s %9s %7s\n", hdr[0], hdr[1],
                  hdr[2], hdr[3], hdr[4], hdr[5], hdr[6], hdr[7], hdr[8], hdr[9]);
    o << b;
  }
  for (const Row& r : rows) {
    const std::string cells[] = {
        r.scene,
        r.method,
        std::to_string(r.at_edgels.evaluated),
        fmt("%.2f", r.at_edgels.pct(r.at_edgels.bad1)),
        fmt("%.2f", r.at_edgels.pct(r.at_edgels.bad2)),
        fmt("%.2f", r.at_edgels.pct(r.at_edgels.invalid)),
        fmt("%.1f", r.density_pct),
        r.dense.evaluated ? fmt("%.2f", r.dense.pct(r.dense.bad2)) : std::string("-"),
        fmt("%.2f", r.ms),
        fmt("%.2f", r.ratio),
    };
    if (markdown) {
      o << "|";
      for (const std::string& c : cells) o << " " << c << " |";
      o << "\n";
    } else {
      char b[256];
      std::snprintf(b, sizeof b, "%-8s %-6s %7s %9s %9s %9s %9s %15s %9s %7s\n", cells[0].c_str(),
                    cells[1].c_str(), cells[2].c_str(), cells[3].c_str(), cells[4].c_str(),
                    cells[5].c_str(), cells[6].c_str(), cells[7].c_str(), cells[8].c_str(),
                    cells[9].c_str());
      o << b;
    }
  }
  return o.str();
}

}  // namespace

int run_eval(const EvalArgs& args) {
  // On the heap, once: a static workspace's initialised members would put its 12 MB into the
  // executable's data segment.
  static const std::unique_ptr<Workspace> workspace = std::make_unique<Workspace>();
  Workspace& ws = *workspace;
  std::vector<core::MatchedEdgel> storage(kProfile.max_matches);
  std::vector<Row> rows;
  cv::setNumThreads(1);
  for (const std::string& name : args.scenes) {
    const SceneInfo* scene = nullptr;
    for (const SceneInfo& s : kScenes)
      if (name == s.name) scene = &s;
    if (!scene) {
      std::fprintf(stderr, "marvel-stereo: unknown scene '%s' (tsukuba, venus, teddy)\n",
                   name.c_str());
      return 1;
    }
    const std::filesystem::path dir = std::filesystem::path(args.middlebury_dir) / name;
    Pair pair;
    ToolError err;
    if (!load_pair(dir / "imL.png", dir / "imR.png", pair, err)) {
      std::fprintf(stderr, "marvel-stereo: %s\n", err.message.c_str());
      return 1;
    }
    imageio::Image8 truth, nonocc;
    for (auto [file, img] :
         {std::pair{"groundtruth.png", &truth}, std::pair{"nonocc.png", &nonocc}}) {
      auto r = imageio::read_image_u8(dir / file);
      if (!r) {
        std::fprintf(stderr, "marvel-stereo: %s\n", r.error().describe().c_str());
        return 1;
      }
      if (r->width() != pair.left.width() || r->height() != pair.left.height()) {
        std::fprintf(stderr, "marvel-stereo: %s: size differs from imL.png\n",
                     (dir / file).string().c_str());
        return 1;
      }
      *img = std::move(*r);
    }
    const auto inside = [&](int x, int y) {
      return x >= 0 && y >= 0 && x < nonocc.width() && y < nonocc.height() && nonocc(x, y) == 255 &&
             truth(x, y) > 0;
    };
    const auto gt = [&](int x, int y) { return truth(x, y) / scene->truth_scale; };

    // Ours: the same parameters as the core's Middlebury test.
    cs::MatchParams mp;
    mp.max_disparity_px = scene->max_disparity;
    mp.vertical_tolerance_px = 0;
    const cs::EdgeParams ep;
    const cs::StereoMatcher matcher(ep, mp);
    MatchRun run;
    bool ok = true;
    const double ours_ms =
        median_ms(args.runs, [&] { ok = ok && run_matcher(pair, matcher, ws, storage, run, err); });
    if (!ok) {
      std::fprintf(stderr, "marvel-stereo: %s: %s\n", (dir / "imL.png").string().c_str(),
                   err.message.c_str());
      return 1;
    }
    std::vector<std::pair<int, int>> pixels;  // our matched edgels inside nonocc
    Row ours{name, "ours", {}, {}, 0.0, ours_ms, 1.0};
    for (const core::MatchedEdgel& e : run.matches) {
      const int x = static_cast<int>(std::lround(e.x_left_px));
      if (!inside(x, e.y_px)) continue;
      pixels.emplace_back(x, e.y_px);
      add(ours.at_edgels, e.disparity_px, gt(x, e.y_px), true);
    }
    std::size_t edgels = 0;
    for (const core::EdgePoint& q : ws.left_points(ep.scale_count - 1))
      if (inside(q.x_pixel, q.y_px)) ++edgels;
    ours.density_pct =
        edgels ? 100.0 * static_cast<double>(ours.at_edgels.evaluated) / static_cast<double>(edgels)
               : 0.0;
    rows.push_back(ours);

    // OpenCV on the same pair, one thread.
    const cv::Mat l = opencv_view(pair.left.pixels().data(), pair.left.width(), pair.left.height());
    const cv::Mat r =
        opencv_view(pair.right.pixels().data(), pair.right.width(), pair.right.height());
    cv::Ptr<cv::StereoMatcher> bm = make_stereo_bm(scene->max_disparity);
    cv::Ptr<cv::StereoMatcher> sgbm = make_stereo_sgbm(scene->max_disparity);
    const std::pair<const char*, cv::Ptr<cv::StereoMatcher>> methods[] = {{"BM", bm},
                                                                          {"SGBM", sgbm}};
    for (const auto& [mname, m] : methods) {
      cv::Mat disp;
      const double ms = median_ms(args.runs, [&] { m->compute(l, r, disp); });
      Row row{name, mname, {}, {}, -1.0, ms, ours_ms > 0.0 ? ms / ours_ms : 0.0};
      const auto at = [&](int x, int y, Score& s) {
        const std::int16_t v = disp.at<std::int16_t>(y, x);  // fixed point, 4 fraction bits
        add(s, v / 16.0, gt(x, y), v >= 0);
      };
      for (const auto& [x, y] : pixels) at(x, y, row.at_edgels);
      for (int y = 0; y < nonocc.height(); ++y)
        for (int x = 0; x < nonocc.width(); ++x)
          if (inside(x, y)) at(x, y, row.dense);
      // OpenCV density: valid disparities among all nonocc pixels with truth.
      row.density_pct = row.dense.evaluated ? 100.0 - row.dense.pct(row.dense.invalid) : 0.0;
      rows.push_back(row);
    }
  }
  const std::string text = table(rows, false);
  std::printf("%s", text.c_str());
  if (!args.report.empty()) {
    std::ofstream f(args.report);
    f << "<!-- written by marvel-stereo eval -->\n\n" << table(rows, true);
    f.close();
    if (!f) {
      std::fprintf(stderr, "marvel-stereo: %s: cannot write the report\n", args.report.c_str());
      return 1;
    }
    std::printf("wrote %s\n", args.report.c_str());
  }
  return 0;
}

}  // namespace marvel::tools::stereo
