// marvel-eval's HTML report opened in a real browser: a quick `marvel-eval all` (the simulated
// protocol with the short update sweep, one laser log) rendered by headless Chromium. The
// rendered DOM must hold the goals table, both parts' summary tables and every SVG plot; the
// screenshot of the top of the page (the goals) must have the window's size and show text and
// the coloured met / not-met cells. Skipped (77) without Chromium or without the rendered tour.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <vector>

#include "marvel/imageio/read.hpp"
#include "recorded_tour.hpp"
#include "run_program.hpp"

namespace fs = std::filesystem;

namespace {

constexpr int kWidth = 1280;
constexpr int kHeight = 900;

std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

/// Chromium in headless mode, bounded by `timeout` so that a stuck browser cannot hang the test.
/// --no-sandbox: the tests may run as root, where Chromium's sandbox refuses to start.
marvel::test::RunResult chromium(const std::string& exe, const fs::path& profile,
                                 const std::vector<std::string>& extra) {
  std::vector<std::string> args{"--kill-after=10",
                                "120",
                                exe,
                                "--headless",
                                "--no-sandbox",
                                "--disable-gpu",
                                "--disable-dev-shm-usage",
                                "--disable-background-networking",
                                "--disable-extensions",
                                "--no-first-run",
                                "--no-default-browser-check",
                                "--hide-scrollbars",
                                "--user-data-dir=" + profile.string()};
  args.insert(args.end(), extra.begin(), extra.end());
  return marvel::test::run_program("timeout", args);
}

}  // namespace

TEST_CASE("marvel-eval's report renders in headless Chromium", "[.browser]") {
  const char* env = std::getenv("MARVEL_CHROMIUM");
  const std::string exe = env != nullptr && *env != '\0' ? env : "/usr/bin/chromium";
  if (::access(exe.c_str(), X_OK) != 0) {
    WARN("Chromium is not installed (" << exe << "; tools/setup/install-deps.sh installs it)");
    std::exit(77);
  }
  const fs::path tour = marvel::test::recorded_tour_or_skip();
  const fs::path out = fs::path(MARVEL_BINARY_DIR) / "var" / "eval" / "browser-check";
  fs::remove_all(out);
  const auto eval = marvel::test::run_program(
      MARVEL_EVAL_EXE, {"all", "--quick", "--tour", tour.string(), "--scenes",
                        std::string(MARVEL_SOURCE_DIR) + "/sim/scenes", "--logs",
                        std::string(MARVEL_SHARED_DATA_DIR) + "/laser/carmen", "--log", "aces",
                        "--out", out.string()});
  INFO(eval.output);
  REQUIRE(eval.exit_code == 0);
  const fs::path html = out / "report.html";
  REQUIRE(fs::exists(html));
  std::ifstream in(html, std::ios::binary);
  const std::string page((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string url = "file://" + fs::absolute(html).string();

  // The DOM after Chromium parsed and laid out the page.
  const auto dom = chromium(exe, out / "profile-dom", {"--dump-dom", url});
  REQUIRE(dom.exit_code == 0);
  for (const char* id : {"goals-summary", "sim-protocol-summary", "laser-summary"}) {
    INFO(id);
    CHECK(count_of(dom.output, std::string("id=\"") + id + "\"") == 1);
  }
  // The goals table comes first, before the parts' sections.
  CHECK(dom.output.find("id=\"goals-summary\"") < dom.output.find("id=\"sim-protocol-summary\""));
  // Five goals of the simulated protocol and three of the laser logs, each met or not.
  CHECK(count_of(dom.output, "<tr class=\"met\">") +
            count_of(dom.output, "<tr class=\"not-met\">") ==
        count_of(page, "<tr class=\"met\">") + count_of(page, "<tr class=\"not-met\">"));
  CHECK(count_of(page, "<tr class=\"met\">") + count_of(page, "<tr class=\"not-met\">") >= 8 + 2);
  // Every SVG plot and picture of the page is in the DOM, and their marks with them.
  const std::size_t svgs = count_of(page, "<svg");
  std::printf("[browser] report %zu bytes, %zu SVG elements; DOM %zu bytes\n", page.size(), svgs,
              dom.output.size());
  CHECK(svgs > 20);
  CHECK(count_of(dom.output, "<svg") == svgs);
  CHECK(count_of(dom.output, "<circle") == count_of(page, "<circle"));

  // A screenshot of the top of the page: the goals table.
  const fs::path png = out / "summary.png";
  const auto shot =
      chromium(exe, out / "profile-shot",
               {"--window-size=" + std::to_string(kWidth) + "," + std::to_string(kHeight),
                "--screenshot=" + png.string(), url});
  INFO(shot.output);
  REQUIRE(shot.exit_code == 0);
  REQUIRE(fs::exists(png));
  const auto image = marvel::imageio::read_image_rgb8(png);
  if (!image) FAIL(image.error().describe());
  CHECK(image->width() == kWidth);
  CHECK(image->height() == kHeight);
  std::set<std::uint32_t> colours;
  std::size_t ink = 0, red = 0, green = 0;
  for (const auto p : image->pixels()) {
    colours.insert((std::uint32_t{p.r} << 16) | (std::uint32_t{p.g} << 8) | p.b);
    ink += p.r < 96 && p.g < 96 && p.b < 96 ? 1 : 0;    // text
    red += p.r > 140 && p.g < 70 && p.b < 70 ? 1 : 0;   // "not met"
    green += p.g > 90 && p.r < 60 && p.b < 60 ? 1 : 0;  // "met"
  }
  const std::size_t pixels = image->pixels().size();
  std::printf("[browser] screenshot %dx%d: %zu colours, %.1f %% text, %zu red, %zu green pixels\n",
              image->width(), image->height(), colours.size(),
              100.0 * static_cast<double>(ink) / static_cast<double>(pixels), red, green);
  CHECK(colours.size() > 32);  // anti-aliased text, table borders and shading
  CHECK(ink * 200 > pixels);   // text was drawn (fonts found): over 0.5 % of the pixels
  CHECK(ink * 2 < pixels);     // and the page is not a dark or black image
  CHECK(red + green > 100);    // the result column's colours (the report's CSS applied)
  // The browser profiles are scratch (several MB each); the report and the screenshot stay.
  fs::remove_all(out / "profile-dom");
  fs::remove_all(out / "profile-shot");
}
