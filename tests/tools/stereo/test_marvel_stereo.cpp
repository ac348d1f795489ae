// Integration tests of the built marvel-stereo program: eval report, pair pictures, bad inputs.
#include <catch2/catch.hpp>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "marvel/imageio/read.hpp"
#include "marvel/imageio/write.hpp"
#include "run_program.hpp"
#include "temp_dir.hpp"

namespace fs = std::filesystem;

namespace {

const fs::path kMiddlebury = fs::path(MARVEL_SHARED_DATA_DIR) / "stereo" / "middlebury-v2";

using marvel::test::RunResult;

RunResult run(const std::vector<std::string>& args) {
  return marvel::test::run_program(MARVEL_STEREO_EXE, args);
}

/// The markdown row "| scene | method | ... |" split into its cells.
std::vector<std::string> cells_of(const std::string& report, const std::string& scene,
                                  const std::string& method) {
  std::istringstream in(report);
  const std::string prefix = "| " + scene + " | " + method + " |";
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(prefix, 0) != 0) continue;
    std::vector<std::string> cells;
    std::istringstream row(line.substr(1));
    for (std::string c; std::getline(row, c, '|');) {
      const auto b = c.find_first_not_of(' ');
      const auto e = c.find_last_not_of(' ');
      cells.push_back(b == std::string::npos ? std::string() : c.substr(b, e - b + 1));
    }
    return cells;
  }
  return {};
}

bool have_middlebury() { return fs::exists(kMiddlebury / "tsukuba" / "imL.png"); }

}  // namespace

TEST_CASE("marvel-stereo eval on tsukuba writes a markdown report with sane figures") {
  if (!have_middlebury()) {
    WARN("Middlebury data missing under " << kMiddlebury.string());
    return;
  }
  marvel::test::TempDir dir("marvel-stereo-eval");
  const fs::path report = dir.path() / "report.md";
  const RunResult r = run({"eval", "--middlebury", kMiddlebury.string(), "--scenes", "tsukuba",
                           "--runs", "1", "--report", report.string()});
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  REQUIRE(fs::exists(report));
  std::ifstream f(report);
  const std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  INFO(text);
  // Columns: scene, method, pixels, bad-1, bad-2, invalid, density, dense bad-2, ms, x ours.
  for (const char* method : {"ours", "BM", "SGBM"}) {
    const auto c = cells_of(text, "tsukuba", method);
    CAPTURE(method);
    REQUIRE(c.size() >= 10);
    const double pixels = std::stod(c[2]);
    const double bad1 = std::stod(c[3]);
    const double bad2 = std::stod(c[4]);
    const double invalid = std::stod(c[5]);
    const double density = std::stod(c[6]);
    const double ms = std::stod(c[8]);
    CHECK(pixels > 5000.0);
    CHECK(bad1 >= bad2);
    CHECK(bad2 >= 0.0);
    CHECK(bad1 < 40.0);
    CHECK(invalid >= 0.0);
    CHECK(invalid <= bad2);
    CHECK(density > 20.0);
    CHECK(density <= 100.0);
    CHECK(ms > 0.0);
    CHECK(ms < 5000.0);
  }
  const auto ours = cells_of(text, "tsukuba", "ours");
  REQUIRE(ours.size() >= 10);
  CHECK(std::stod(ours[3]) < 10.0);  // the core test's bar (bad-1.0)
  CHECK(std::stod(ours[5]) == 0.0);  // every evaluated edgel of ours has a disparity
}

TEST_CASE("marvel-stereo pair on a Middlebury pair writes the pictures") {
  if (!have_middlebury()) {
    WARN("Middlebury data missing under " << kMiddlebury.string());
    return;
  }
  marvel::test::TempDir dir("marvel-stereo-pair");
  const fs::path out = dir.path() / "out";
  const RunResult r = run({"pair", (kMiddlebury / "tsukuba" / "imL.png").string(),
                           (kMiddlebury / "tsukuba" / "imR.png").string(), "--out", out.string(),
                           "--max-disparity", "15", "--vertical-tolerance", "0"});
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  for (const char* name : {"disparity.png", "stages.png"}) {
    CAPTURE(name);
    auto info = marvel::imageio::read_image_info(out / name);
    REQUIRE(info.has_value());
    CHECK(info->width >= 384);
    CHECK(info->height >= 288);
    CHECK(info->color == marvel::imageio::ColorType::rgb);
  }
}

TEST_CASE("marvel-stereo rejects bad inputs with a message naming the file") {
  marvel::test::TempDir dir("marvel-stereo-bad");
  const fs::path small = dir.path() / "small.png";
  const fs::path large = dir.path() / "large.png";
  REQUIRE(marvel::imageio::write_png(small, marvel::imageio::Image8(40, 30, 128).view()));
  REQUIRE(marvel::imageio::write_png(large, marvel::imageio::Image8(48, 30, 128).view()));
  const fs::path missing = dir.path() / "no-such-left.png";

  SECTION("missing left image") {
    const RunResult r =
        run({"pair", missing.string(), small.string(), "--out", (dir.path() / "o").string()});
    INFO(r.output);
    CHECK(r.exit_code != 0);
    CHECK(r.output.find("no-such-left.png") != std::string::npos);
  }
  SECTION("sizes differ") {
    const RunResult r =
        run({"pair", small.string(), large.string(), "--out", (dir.path() / "o").string()});
    INFO(r.output);
    CHECK(r.exit_code != 0);
    CHECK(r.output.find("large.png") != std::string::npos);
    CHECK(r.output.find("differs") != std::string::npos);
  }
  SECTION("missing Middlebury directory") {
    const RunResult r =
        run({"eval", "--middlebury", (dir.path() / "nowhere").string(), "--scenes", "tsukuba"});
    INFO(r.output);
    CHECK(r.exit_code != 0);
    CHECK(r.output.find("nowhere") != std::string::npos);
  }
  SECTION("unknown scene") {
    const RunResult r = run({"eval", "--middlebury", kMiddlebury.string(), "--scenes", "cones"});
    INFO(r.output);
    CHECK(r.exit_code != 0);
    CHECK(r.output.find("cones") != std::string::npos);
  }
}
