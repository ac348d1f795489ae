// marvel-stereo `pair`: matched edges coloured by disparity, and the finest channel's stages.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <system_error>

#include "marvel/imageio/draw.hpp"
#include "marvel/imageio/write.hpp"
#include "stereo_tool.hpp"

namespace marvel::tools::stereo {

namespace {

namespace cs = core::stereo;
using imageio::ImageRgb8;
using imageio::Rgb8;

using imageio::draw_text;
using imageio::fill_rect;
using imageio::text_width;

std::string number(float v) {
  std::array<char, 32> buf{};
  if (std::fabs(v - std::round(v)) < 0.05f)
    std::snprintf(buf.data(), buf.size(), "%d", static_cast<int>(std::lround(v)));
  else
    std::snprintf(buf.data(), buf.size(), "%.1f", static_cast<double>(v));
  return buf.data();
}

/// The grey image dimmed to 60 % into `dst` at (x0, y0), each pixel as a k x k block.
void blit_grey(ImageRgb8& dst, const imageio::Image8& src, int x0, int y0, int k) {
  for (int y = 0; y < src.height(); ++y)
    for (int x = 0; x < src.width(); ++x) {
      const auto v = static_cast<std::uint8_t>(src(x, y) * 6 / 10);
      fill_rect(dst, x0 + x * k, y0 + y * k, k, k, Rgb8{v, v, v});
    }
}

/// A horizontal colour bar lo..hi at (x0, y0), `w` x `h`, labelled at 5 ticks below it.
void draw_bar(ImageRgb8& img, int x0, int y0, int w, int h, float lo, float hi, int scale) {
  for (int x = 0; x < w; ++x) {
    const float d = lo + (hi - lo) * static_cast<float>(x) / static_cast<float>(std::max(1, w - 1));
    fill_rect(img, x0 + x, y0, 1, h, disparity_colour(d, lo, hi));
  }
  for (int i = 0; i <= 4; ++i) {
    const int x = x0 + (w - 1) * i / 4;
    fill_rect(img, x, y0 + h, 1, 3 * scale, Rgb8{255, 255, 255});
    const std::string t = number(lo + (hi - lo) * static_cast<float>(i) / 4.0f);
    const int tw = text_width(t, scale);
    const int tx = std::clamp(x - tw / 2, 0, img.width() - tw);
    draw_text(img, tx, y0 + h + 4 * scale, t, scale, Rgb8{255, 255, 255});
  }
}

bool write(const std::filesystem::path& path, const ImageRgb8& img) {
  auto w = imageio::write_png(path, img.view());
  if (!w) {
    std::fprintf(stderr, "marvel-stereo: %s\n", w.error().describe().c_str());
    return false;
  }
  std::printf("wrote %s (%dx%d)\n", path.string().c_str(), img.width(), img.height());
  return true;
}

struct Stage {
  std::uint8_t bit;
  const char* name;
};

/// The small multiples, in pipeline order (thesis Figs. 3-11..3-16, then the output).
constexpr std::array<Stage, 8> kStages{{
    {cs::stage_mark::any_candidate, "any candidate after thinning"},
    {cs::stage_mark::matched, "unique after matching (3-11)"},
    {cs::stage_mark::extension, "after extension 5-2.a (3-12)"},
    {cs::stage_mark::figural, "after figural continuity 5-2.b (3-13)"},
    {cs::stage_mark::gradient, "after gradient check 5-2.c (3-14)"},
    {cs::stage_mark::subsumption, "after subsumption 5-3.a (3-15)"},
    {cs::stage_mark::consistent, "after consistency 5-3.b (3-16)"},
    {cs::stage_mark::output, "output after steps 6-8"},
}};

}  // namespace

Rgb8 disparity_colour(float d, float lo, float hi) noexcept {
  const double t = std::clamp(hi > lo ? (static_cast<double>(d) - lo) / (hi - lo) : 0.5, 0.0, 1.0);
  // Polynomial fit of the "turbo" colour map (A. Mikhailov, Google, 2019; Apache-2.0).
  const double r =
      0.13572138 +
      t * (4.61539260 +
           t * (-42.66032258 + t * (132.13108234 + t * (-152.94239396 + t * 59.28637943))));
  const double g =
      0.09140261 +
      t * (2.19418839 + t * (4.84296658 + t * (-14.18503333 + t * (4.27729857 + t * 2.82956604))));
  const double b =
      0.10667330 +
      t * (12.64194608 +
           t * (-60.58204836 + t * (110.36276771 + t * (-89.90310912 + t * 27.34824973))));
  const auto q = [](double v) {
    return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0, 1.0) * 255.0));
  };
  return Rgb8{q(r), q(g), q(b)};
}

int run_pair(const PairArgs& args) {
  Pair pair;
  ToolError err;
  if (!load_pair(args.left, args.right, pair, err)) {
    std::fprintf(stderr, "marvel-stereo: %s\n", err.message.c_str());
    return 1;
  }
  cs::MatchParams mp;
  mp.min_disparity_px = args.min_disparity;
  mp.max_disparity_px = args.max_disparity;
  mp.vertical_offset_px = args.vertical_offset;
  mp.centre_offset_x_px = args.centre_offset;
  mp.vertical_tolerance_px = args.vertical_tolerance;
  const cs::EdgeParams ep;
  if (auto v = cs::StereoMatcher::validate(ep, mp); !v) {
    std::fprintf(stderr, "marvel-stereo: invalid matcher parameters: %s\n",
                 std::string(core::to_string(v.error())).c_str());
    return 1;
  }
  std::error_code ec;
  std::filesystem::create_directories(args.out_dir, ec);
  if (ec) {
    std::fprintf(stderr, "marvel-stereo: %s: cannot create directory: %s\n", args.out_dir.c_str(),
                 ec.message().c_str());
    return 1;
  }
  // On the heap, once: a static workspace's initialised members would put its 12 MB into the
  // executable's data segment.
  static const std::unique_ptr<Workspace> workspace = std::make_unique<Workspace>();
  Workspace& ws = *workspace;
  std::vector<core::MatchedEdgel> storage(kProfile.max_matches);
  const cs::StereoMatcher matcher(ep, mp);
  MatchRun run;
  if (!run_matcher(pair, matcher, ws, storage, run, err)) {
    std::fprintf(stderr, "marvel-stereo: %s: %s\n", args.left.c_str(), err.message.c_str());
    return 1;
  }
  const float lo = mp.min_disparity_px;
  const float hi = mp.max_disparity_px;
  const int w = pair.left.width();
  const int h = pair.left.height();
  const std::size_t finest = ep.scale_count - 1;
  std::printf("%s: %dx%d, disparity %s..%s px, %u matched edgels (finest channel: %zu points)\n",
              args.left.c_str(), w, h, number(lo).c_str(), number(hi).c_str(), run.stats.matched,
              ws.left_points(finest).size());

  // Matched edges over the left image, k x k blocks, with the colour bar below.
  {
    const int k = w < 320 ? 3 : 2;
    const int ts = k;  // text scale
    const int bar_h = 10 * ts;
    const int margin = 6 * ts;
    ImageRgb8 img(w * k, h * k + bar_h + 12 * ts + margin, Rgb8{0, 0, 0});
    blit_grey(img, pair.left, 0, 0, k);
    for (const core::MatchedEdgel& e : run.matches) {
      const int x = static_cast<int>(std::lround(e.x_left_px));
      fill_rect(img, x * k, e.y_px * k, k, k, disparity_colour(e.disparity_px, lo, hi));
    }
    const int bar_w = img.width() - 2 * margin;
    draw_bar(img, margin, h * k + margin / 2, bar_w, bar_h, lo, hi, ts);
    if (!write(std::filesystem::path(args.out_dir) / "disparity.png", img)) return 1;
  }

  // Survivors of each stage of the finest channel, 4 x 2 small multiples numbered 1..8.
  {
    const auto pts = ws.left_points(finest);
    const auto marks = ws.stage_marks(finest);
    const auto disp = ws.point_disparities(finest);
    const int k = 1;
    const int ts = 2;
    const int gap = 6;
    const int pw = w * k;
    const int ph = h * k;
    const int bar_h = 8 * ts;
    ImageRgb8 img(4 * pw + 5 * gap, 2 * ph + 3 * gap + bar_h + 12 * ts, Rgb8{0, 0, 0});
    for (std::size_t s = 0; s < kStages.size(); ++s) {
      const int px = gap + static_cast<int>(s % 4) * (pw + gap);
      const int py = gap + static_cast<int>(s / 4) * (ph + gap);
      blit_grey(img, pair.left, px, py, k);
      std::size_t n = 0;
      for (std::size_t i = 0; i < pts.size(); ++i) {
        if (!(marks[i] & kStages[s].bit)) continue;
        ++n;
        const Rgb8 c =
            disp[i] == cs::kNoDisparity ? Rgb8{255, 255, 255} : disparity_colour(disp[i], lo, hi);
        fill_rect(img, px + pts[i].x_pixel * k, py + pts[i].y_px * k, k, k, c);
      }
      const std::string label = std::to_string(s + 1);
      fill_rect(img, px, py, text_width(label, 3) + 6, 5 * 3 + 6, Rgb8{0, 0, 0});
      draw_text(img, px + 3, py + 3, label, 3, Rgb8{255, 255, 0});
      std::printf("  stage %zu %-40s %6zu of %zu points\n", s + 1, kStages[s].name, n, pts.size());
    }
    draw_bar(img, gap, 2 * ph + 3 * gap - gap / 2, img.width() - 2 * gap, bar_h, lo, hi, ts);
    if (!write(std::filesystem::path(args.out_dir) / "stages.png", img)) return 1;
  }
  return 0;
}

}  // namespace marvel::tools::stereo
