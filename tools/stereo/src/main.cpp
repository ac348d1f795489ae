// marvel-stereo: the Chapter-3 matcher on one pair (pictures) and the Middlebury evaluation.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <string>

#include "marvel/core/error.hpp"
#include "marvel/imageio/read.hpp"
#include "stereo_tool.hpp"

namespace marvel::tools::stereo {

bool load_pair(const std::filesystem::path& left, const std::filesystem::path& right, Pair& out,
               ToolError& err) {
  auto l = imageio::read_image_u8(left);
  if (!l) {
    err.message = l.error().describe();
    return false;
  }
  auto r = imageio::read_image_u8(right);
  if (!r) {
    err.message = r.error().describe();
    return false;
  }
  if (l->width() != r->width() || l->height() != r->height()) {
    err.message = right.string() + ": size " + std::to_string(r->width()) + "x" +
                  std::to_string(r->height()) + " differs from " + left.string() + " (" +
                  std::to_string(l->width()) + "x" + std::to_string(l->height()) + ")";
    return false;
  }
  if (l->width() > kProfile.max_image_width || l->height() > kProfile.max_image_height) {
    err.message = left.string() + ": " + std::to_string(l->width()) + "x" +
                  std::to_string(l->height()) + " is larger than the " +
                  std::to_string(kProfile.max_image_width) + "x" +
                  std::to_string(kProfile.max_image_height) + " workspace";
    return false;
  }
  out.left = std::move(*l);
  out.right = std::move(*r);
  return true;
}

bool run_matcher(const Pair& pair, const core::stereo::StereoMatcher& matcher, Workspace& ws,
                 std::vector<core::MatchedEdgel>& storage, MatchRun& run, ToolError& err) {
  core::Bounded<core::MatchedEdgel> out(storage);
  auto st = matcher.run(pair.left.view(), pair.right.view(), ws, out);
  if (!st) {
    err.message = std::string("matcher: ") + std::string(core::to_string(st.error()));
    return false;
  }
  run.stats = *st;
  run.matches.assign(out.begin(), out.end());
  return true;
}

}  // namespace marvel::tools::stereo

int main(int argc, char** argv) {
  namespace st = marvel::tools::stereo;
  CLI::App app{
      "marvel-stereo: the thesis Chapter-3 edge stereo matcher on one pair, and the "
      "Middlebury v2 evaluation against OpenCV StereoBM/StereoSGBM"};
  app.require_subcommand(1);

  st::PairArgs pa;
  CLI::App* pair = app.add_subcommand("pair", "match one rectified pair and draw pictures");
  pair->add_option("LEFT", pa.left, "left image (PNG/PGM, 8-bit grey or colour)")->required();
  pair->add_option("RIGHT", pa.right, "right image, same size")->required();
  pair->add_option("--out", pa.out_dir, "output directory (disparity.png, stages.png)")->required();
  pair->add_option("--min-disparity", pa.min_disparity, "smallest disparity searched, px")
      ->capture_default_str();
  pair->add_option("--max-disparity", pa.max_disparity, "largest disparity searched, px")
      ->capture_default_str();
  pair->add_option("--vertical-offset", pa.vertical_offset,
                   "dy = cy_right - cy_left, px (thesis rig: -1.165)")
      ->capture_default_str();
  pair->add_option("--centre-offset", pa.centre_offset,
                   "cx_right - cx_left, px, enters the disparity (thesis rig: -5.5)")
      ->capture_default_str();
  pair->add_option("--vertical-tolerance", pa.vertical_tolerance,
                   "epsilon: right rows searched either side of the epipolar row, 0..8")
      ->capture_default_str();

  st::EvalArgs ea;
  CLI::App* eval = app.add_subcommand(
      "eval", "bad-1.0/bad-2.0/density/speed on Middlebury v2, ours vs OpenCV BM and SGBM");
  eval->add_option("--middlebury", ea.middlebury_dir,
                   "directory holding SCENE/{imL,imR,groundtruth,nonocc}.png")
      ->required();
  eval->add_option("--scenes", ea.scenes, "comma-separated: tsukuba,venus,teddy")
      ->delimiter(',')
      ->capture_default_str();
  eval->add_option("--report", ea.report, "write the table as markdown to this file");
  eval->add_option("--runs", ea.runs, "timed runs per method and pair (median reported)")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (pair->parsed()) return st::run_pair(pa);
    if (eval->parsed()) return st::run_eval(ea);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "marvel-stereo: %s\n", e.what());
    return 1;
  }
  return 2;
}
