// marvel-stereo internals: loading a pair, running the matcher, pictures and the evaluation.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "marvel/core/capacity.hpp"
#include "marvel/core/stereo/matcher.hpp"
#include "marvel/imageio/image.hpp"

namespace marvel::tools::stereo {

/// The workspace profile of the tool: images up to 640x480 (Middlebury v2, the thesis rig).
inline constexpr const core::CapacityProfile& kProfile = core::profiles::vga_640x480;
using Workspace = core::stereo::StereoWorkspace<kProfile>;

/// A failure: the message names the file concerned.
struct ToolError {
  std::string message;
};

/// A rectified pair read from two files, checked for equal sizes and the workspace capacity.
struct Pair {
  imageio::Image8 left;
  imageio::Image8 right;
};

/// Reads LEFT and RIGHT as 8-bit grey; an error names the file (missing, unreadable, sizes
/// differ, larger than the workspace).
[[nodiscard]] bool load_pair(const std::filesystem::path& left, const std::filesystem::path& right,
                             Pair& out, ToolError& err);

/// One matcher run: the finest channel's matches and the stats; the workspace keeps the
/// per-point stage marks.
struct MatchRun {
  std::vector<core::MatchedEdgel> matches;
  core::stereo::MatchStats stats{};
};

[[nodiscard]] bool run_matcher(const Pair& pair, const core::stereo::StereoMatcher& matcher,
                               Workspace& ws, std::vector<core::MatchedEdgel>& storage,
                               MatchRun& run, ToolError& err);

/// `pair` subcommand settings.
struct PairArgs {
  std::string left;
  std::string right;
  std::string out_dir;
  float min_disparity = 0.0f;
  float max_disparity = 64.0f;
  float vertical_offset = 0.0f;
  float centre_offset = 0.0f;
  int vertical_tolerance = 1;
};

/// Runs `pair`: writes OUT/disparity.png and OUT/stages.png; returns the exit code.
int run_pair(const PairArgs& args);

/// `eval` subcommand settings.
struct EvalArgs {
  std::string middlebury_dir;
  std::vector<std::string> scenes{"tsukuba", "venus", "teddy"};
  std::string report;
  int runs = 5;
};

/// Runs `eval`: prints the table and writes it as markdown; returns the exit code.
int run_eval(const EvalArgs& args);

/// Colour of disparity `d` in [lo, hi] (turbo-like map, blue = far/small, red = near/large).
[[nodiscard]] imageio::Rgb8 disparity_colour(float d, float lo, float hi) noexcept;

}  // namespace marvel::tools::stereo
