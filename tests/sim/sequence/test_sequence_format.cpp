// Tests of the recorded sequence format: writer/reader round trip, atomic manifest, validation.
#include <catch2/catch.hpp>

#include <bit>
#include <cstring>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>

#include "marvel/imageio/read.hpp"
#include "marvel/imageio/write.hpp"
#include "marvel/sim/sequence/pfm.hpp"
#include "marvel/sim/sequence/sequence_reader.hpp"
#include "marvel/sim/sequence/sequence_writer.hpp"
#include "synthetic_sequence.hpp"

using namespace marvel;

namespace {

void require_same_pose(const hal::Pose2& got, const hal::Pose2& want) {
  REQUIRE(got.x_m == want.x_m);
  REQUIRE(got.y_m == want.y_m);
  REQUIRE(got.theta_rad == want.theta_rad);
}

void require_same_header(const sim::SequenceHeader& got, const sim::SequenceHeader& want) {
  REQUIRE(got.description == want.description);
  REQUIRE(got.source == want.source);
  REQUIRE(got.mode == want.mode);
  REQUIRE(got.calibration_reference == want.calibration_reference);
  const core::StereoRig &g = got.rig, &w = want.rig;
  REQUIRE(g.image == w.image);
  REQUIRE(g.pixel_width_mm == w.pixel_width_mm);
  REQUIRE(g.pixel_height_mm == w.pixel_height_mm);
  REQUIRE(g.focal_length_mm == w.focal_length_mm);
  REQUIRE(g.baseline_mm == w.baseline_mm);
  REQUIRE(g.camera_height_mm == w.camera_height_mm);
  REQUIRE(g.left_centre.x_px == w.left_centre.x_px);
  REQUIRE(g.left_centre.y_px == w.left_centre.y_px);
  REQUIRE(g.right_centre.x_px == w.right_centre.x_px);
  REQUIRE(g.right_centre.y_px == w.right_centre.y_px);
  REQUIRE(got.visit_truth.has_value() == want.visit_truth.has_value());
  if (want.visit_truth) {
    REQUIRE(got.visit_truth->room == want.visit_truth->room);
    REQUIRE(got.visit_truth->pose.has_value() == want.visit_truth->pose.has_value());
    if (want.visit_truth->pose) require_same_pose(*got.visit_truth->pose, *want.visit_truth->pose);
  }
}

void require_same_view(const sim::SequenceView& got, const sim::SequenceView& want) {
  INFO("view " << want.index);
  REQUIRE(got.index == want.index);
  REQUIRE(got.commanded_angle_deg == want.commanded_angle_deg);
  REQUIRE(got.reported_angle_deg == want.reported_angle_deg);
  REQUIRE(got.left_timestamp_ns == want.left_timestamp_ns);
  REQUIRE(got.right_timestamp_ns == want.right_timestamp_ns);
  REQUIRE(got.odometry.has_value() == want.odometry.has_value());
  if (want.odometry) {
    REQUIRE(got.odometry->timestamp_ns == want.odometry->timestamp_ns);
    require_same_pose(got.odometry->pose, want.odometry->pose);
    require_same_pose(got.odometry->increment, want.odometry->increment);
  }
  REQUIRE(got.truth.rig_pose.has_value() == want.truth.rig_pose.has_value());
  if (want.truth.rig_pose) require_same_pose(*got.truth.rig_pose, *want.truth.rig_pose);
  REQUIRE(got.truth.angle_deg == want.truth.angle_deg);
}

void require_same_floats(const sim::FloatImage& got, const sim::FloatImage& want) {
  REQUIRE(got.size() == want.size());
  for (std::size_t i = 0; i < want.pixels().size(); ++i) {
    REQUIRE(std::bit_cast<std::uint32_t>(got.pixels()[i]) ==
            std::bit_cast<std::uint32_t>(want.pixels()[i]));
  }
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void spit(const std::filesystem::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << text;
}

/// 1-based line of the `occurrence`-th (1-based) appearance of `anchor` in `text`; 0 if absent.
std::uint32_t line_of(const std::string& text, const std::string& anchor, int occurrence = 1) {
  std::size_t at = std::string::npos;
  std::size_t from = 0;
  for (int i = 0; i < occurrence; ++i) {
    at = text.find(anchor, from);
    if (at == std::string::npos) return 0;
    from = at + 1;
  }
  return static_cast<std::uint32_t>(
      std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n') + 1);
}

void replace_once(std::string& text, const std::string& from, const std::string& to,
                  int occurrence = 1) {
  std::size_t at = std::string::npos, start = 0;
  for (int i = 0; i < occurrence; ++i) {
    at = text.find(from, start);
    REQUIRE(at != std::string::npos);
    start = at + 1;
  }
  text.replace(at, from.size(), to);
}

}  // namespace

TEST_CASE("sequence: writer and reader round-trip every field and pixel", "[unit]") {
  const auto format = GENERATE(sim::SequenceImageFormat::png, sim::SequenceImageFormat::pgm);
  test::TempDir dir("roundtrip");
  const test::SyntheticSequence want = test::make_synthetic();
  // The durable (fsync) path here; the other tests skip the syncs.
  const sim::Sequence written = test::write_synthetic(want, dir.path() / "seq", format, true);

  const auto got = sim::read_sequence(dir.path() / "seq");
  INFO((got ? std::string() : got.error().describe()));
  REQUIRE(got.has_value());
  require_same_header(got->header, want.header);
  require_same_header(written.header, want.header);
  REQUIRE(got->views.size() == want.views.size());
  for (std::size_t k = 0; k < want.views.size(); ++k) {
    require_same_view(got->views[k], want.views[k]);
    require_same_view(written.views[k], want.views[k]);
    const auto left = imageio::read_image_u8(got->file(got->views[k].left_image));
    const auto right = imageio::read_image_u8(got->file(got->views[k].right_image));
    REQUIRE(left.has_value());
    REQUIRE(right.has_value());
    REQUIRE(*left == want.left[k]);
    REQUIRE(*right == want.right[k]);
    const auto info = imageio::read_image_info(got->file(got->views[k].left_image));
    REQUIRE(info.has_value());
    REQUIRE(info->format == (format == sim::SequenceImageFormat::png
                                 ? imageio::FileFormat::png
                                 : imageio::FileFormat::pgm_binary));
    const auto disparity = sim::read_pfm(got->file(got->views[k].truth.left_disparity_file));
    const auto depth = sim::read_pfm(got->file(got->views[k].truth.left_depth_file));
    REQUIRE(disparity.has_value());
    REQUIRE(depth.has_value());
    require_same_floats(*disparity, want.disparity[k]);
    require_same_floats(*depth, want.depth_mm[k]);
  }
  // No temporary manifest is left behind.
  REQUIRE_FALSE(std::filesystem::exists(dir.path() / "seq" / "sequence.toml.tmp"));
}

TEST_CASE("sequence: a sequence without odometry or ground truth round-trips", "[unit]") {
  test::TempDir dir("plain");
  const auto want = test::make_synthetic({.views = 18,
                                          .step_deg = 20.0,
                                          .width = 16,
                                          .height = 12,
                                          .mode = sim::AcquisitionMode::robot_turning,
                                          .odometry = false,
                                          .ground_truth = false});
  test::write_synthetic(want, dir.path());
  const auto got = sim::read_sequence(dir.path());
  REQUIRE(got.has_value());
  require_same_header(got->header, want.header);
  REQUIRE(got->header.mode == sim::AcquisitionMode::robot_turning);
  REQUIRE(got->views.size() == 18);
  for (std::size_t k = 0; k < 18; ++k) {
    require_same_view(got->views[k], want.views[k]);
    REQUIRE(got->views[k].truth.empty());
  }
}

TEST_CASE("sequence: the manifest appears only when the writer finishes", "[unit]") {
  test::TempDir dir("atomic");
  const auto s = test::make_synthetic({.views = 2});
  auto writer = sim::SequenceWriter::create(dir.path(), s.header);
  REQUIRE(writer.has_value());
  REQUIRE(writer->add_view(s.views[0], {.left = s.left[0].view(), .right = s.right[0].view()})
              .has_value());
  // Half-written: images exist, no manifest; the reader refuses the directory.
  REQUIRE(std::filesystem::exists(dir.path() / "view-000-left.png"));
  const auto half = sim::read_sequence(dir.path());
  REQUIRE_FALSE(half.has_value());
  REQUIRE(half.error().code == sim::SequenceErrorCode::manifest_not_found);

  SECTION("writer refuses bad views") {
    // Out of order.
    auto out_of_order =
        writer->add_view(s.views[0], {.left = s.left[0].view(), .right = s.right[0].view()});
    REQUIRE(out_of_order.error().code == sim::SequenceErrorCode::invalid_argument);
    // Wrong size.
    imageio::Image8 small(8, 8);
    REQUIRE(writer->add_view(s.views[1], {.left = small.view(), .right = s.right[1].view()})
                .error()
                .code == sim::SequenceErrorCode::invalid_argument);
    // Odometry in some views only.
    auto no_odo = s.views[1];
    no_odo.odometry.reset();
    REQUIRE(writer->add_view(no_odo, {.left = s.left[1].view(), .right = s.right[1].view()})
                .error()
                .code == sim::SequenceErrorCode::invalid_argument);
    // A file name leaving the directory.
    auto escaping = s.views[1];
    escaping.left_image = "../outside.png";
    REQUIRE(writer->add_view(escaping, {.left = s.left[1].view(), .right = s.right[1].view()})
                .error()
                .code == sim::SequenceErrorCode::invalid_argument);
  }
  SECTION("finish renames the manifest into place; a second sequence is refused") {
    REQUIRE(writer->add_view(s.views[1], {.left = s.left[1].view(), .right = s.right[1].view()})
                .has_value());
    REQUIRE(writer->finish().has_value());
    REQUIRE(sim::read_sequence(dir.path()).has_value());
    REQUIRE(writer->finish().error().code == sim::SequenceErrorCode::invalid_argument);
    REQUIRE(sim::SequenceWriter::create(dir.path(), s.header).error().code ==
            sim::SequenceErrorCode::already_exists);
  }
}

TEST_CASE("sequence: PFM keeps every float bit-exact and refuses broken files", "[unit]") {
  test::TempDir dir("pfm");
  sim::FloatImage image(5, 3);
  for (int y = 0; y < 3; ++y) {
    for (int x = 0; x < 5; ++x)
      image(x, y) = static_cast<float>(x) * 0.1f - static_cast<float>(y) * 1e-7f;
  }
  image(4, 2) = std::numeric_limits<float>::infinity();
  image(0, 0) = -0.0f;
  REQUIRE(sim::write_pfm(dir.path() / "a.pfm", image.view()).has_value());
  const auto back = sim::read_pfm(dir.path() / "a.pfm");
  REQUIRE(back.has_value());
  require_same_floats(*back, image);
  REQUIRE(std::signbit(back->view()(0, 0)));
  // Truncated data and a wrong magic are bad_image; a missing file is missing_file.
  std::string bytes = slurp(dir.path() / "a.pfm");
  spit(dir.path() / "short.pfm", bytes.substr(0, bytes.size() - 3));
  REQUIRE(sim::read_pfm(dir.path() / "short.pfm").error().code ==
          sim::SequenceErrorCode::bad_image);
  bytes[1] = 'F';
  spit(dir.path() / "colour.pfm", bytes);
  REQUIRE(sim::read_pfm(dir.path() / "colour.pfm").error().code ==
          sim::SequenceErrorCode::bad_image);
  REQUIRE(sim::read_pfm(dir.path() / "none.pfm").error().code ==
          sim::SequenceErrorCode::missing_file);
}

namespace {
struct BrokenCase {
  const char* name;
  std::function<void(std::string& manifest, const std::filesystem::path& dir)> damage;
  sim::SequenceErrorCode code;
  std::string key;
  std::string anchor;  ///< Text whose line the error must name (in the damaged manifest).
  int occurrence = 1;
};
}  // namespace

TEST_CASE("sequence: broken manifests give their code, file, line and key", "[unit]") {
  using C = sim::SequenceErrorCode;
  // Written once per process: every DYNAMIC_SECTION re-runs the test case.
  static const test::TempDir dir("broken");
  static const bool written = [] {
    test::write_synthetic(test::make_synthetic(), dir.path() / "good");
    return true;
  }();
  REQUIRE(written);

  const std::vector<BrokenCase> cases = {
      {"unknown key",
       [](std::string& m, auto&) { replace_once(m, "[rig]\n", "[rig]\nfocal_lenght_mm = 8.5\n"); },
       C::unknown_key, "rig.focal_lenght_mm", "focal_lenght_mm"},
      {"unknown key in a view's odometry",
       [](std::string& m, auto&) {
         replace_once(m, "[view.odometry]\n", "[view.odometry]\nspeed_m_per_s = 1.0\n", 2);
       },
       C::unknown_key, "view[1].odometry.speed_m_per_s", "speed_m_per_s"},
      {"wrong type (string for an integer)",
       [](std::string& m, auto&) {
         replace_once(m, "image_width_px = 64", "image_width_px = \"64\"");
       },
       C::wrong_type, "rig.image_width_px", "image_width_px"},
      {"wrong type (float for an integer)",
       [](std::string& m, auto&) { replace_once(m, "index = 3\n", "index = 3.0\n"); },
       C::wrong_type, "view[3].index", "index = 3.0"},
      {"missing key", [](std::string& m, auto&) { replace_once(m, "baseline_mm = 101.6\n", ""); },
       C::missing_key, "rig.baseline_mm", "[rig]"},
      {"missing key in a view",
       [](std::string& m, auto&) {
         const auto at = m.find("right_timestamp_ns = ");
         m.erase(at, m.find('\n', at) - at + 1);
       },
       C::missing_key, "view[0].right_timestamp_ns", "[[view]]"},
      {"out of range",
       [](std::string& m, auto&) {
         replace_once(m, "focal_length_mm = 8.5", "focal_length_mm = 0.0");
       },
       C::out_of_range, "rig.focal_length_mm", "focal_length_mm"},
      {"angle out of range",
       [](std::string& m, auto&) {
         replace_once(m, "commanded_angle_deg = 90.0", "commanded_angle_deg = 360.0");
       },
       C::out_of_range, "view[2].commanded_angle_deg", "commanded_angle_deg = 360.0"},
      {"invalid mode",
       [](std::string& m, auto&) {
         replace_once(m, "mode = \"turntable\"", "mode = \"carousel\"");
       },
       C::invalid_value, "mode", "mode ="},
      {"image path leaving the directory",
       [](std::string& m, auto&) {
         replace_once(m, "\"view-001-left.png\"", "\"../good/view-001-left.png\"");
       },
       C::invalid_value, "view[1].left_image", "../good"},
      {"missing image file",
       [](std::string&, const std::filesystem::path& d) {
         std::filesystem::remove(d / "view-003-left.png");
       },
       C::missing_file, "view[3].left_image", "left_image = \"view-003-left.png\""},
      {"missing ground-truth file",
       [](std::string&, const std::filesystem::path& d) {
         std::filesystem::remove(d / "view-006-left-depth.pfm");
       },
       C::missing_file, "view[6].truth.left_depth", "left_depth = \"view-006-left-depth.pfm\""},
      {"image that is not an image",
       [](std::string&, const std::filesystem::path& d) {
         spit(d / "view-001-right.png", "hello");
       },
       C::bad_image, "view[1].right_image", "right_image = \"view-001-right.png\""},
      {"image of the wrong size",
       [](std::string&, const std::filesystem::path& d) {
         imageio::Image8 small(32, 24, 7);
         REQUIRE(imageio::write_png(d / "view-002-right.png", small.view()).has_value());
       },
       C::inconsistent, "view[2].right_image", "right_image = \"view-002-right.png\""},
      {"duplicate index",
       [](std::string& m, auto&) { replace_once(m, "index = 5\n", "index = 2\n"); },
       C::duplicate_index, "view[5].index", "index = 2", 2},
      {"view count disagrees",
       [](std::string& m, auto&) { replace_once(m, "view_count = 8", "view_count = 9"); },
       C::view_count_mismatch, "view_count", "view_count"},
      {"bad format_version",
       [](std::string& m, auto&) { replace_once(m, "format_version = 1", "format_version = 2"); },
       C::unsupported_version, "format_version", "format_version"},
      {"TOML syntax error",
       [](std::string& m, auto&) {
         replace_once(m, "baseline_mm = 101.6", "baseline_mm = = 101.6");
       },
       C::parse_error, "", "baseline_mm"},
      {"timestamps going back",
       [](std::string& m, auto&) {
         replace_once(m, "left_timestamp_ns = 11000000000", "left_timestamp_ns = 10");
       },
       C::inconsistent, "view[4].left_timestamp_ns", "left_timestamp_ns = 10\n"},
      {"odometry in some views only",
       [](std::string& m, auto&) {
         const auto at = m.rfind("[view.odometry]");
         m.erase(at, m.find("[view.truth]", at) - at);
       },
       C::inconsistent, "view[7].odometry", "[[view]]", 8},
  };
  for (const BrokenCase& c : cases) {
    DYNAMIC_SECTION(c.name) {
      const std::filesystem::path d = dir.path() / "case";
      std::filesystem::remove_all(d);
      std::filesystem::copy(dir.path() / "good", d);
      std::string manifest = slurp(d / "sequence.toml");
      c.damage(manifest, d);
      spit(d / "sequence.toml", manifest);
      const auto got = sim::read_sequence(d);
      REQUIRE_FALSE(got.has_value());
      const sim::SequenceError& e = got.error();
      const std::string text = e.describe();
      INFO(text);
      REQUIRE(e.code == c.code);
      REQUIRE(e.key == c.key);
      const std::uint32_t want_line = line_of(manifest, c.anchor, c.occurrence);
      REQUIRE(want_line > 0);
      REQUIRE(e.line == want_line);
      REQUIRE(e.file == (d / "sequence.toml").string());
      REQUIRE(text.find((d / "sequence.toml").string() + ":" + std::to_string(want_line) + ":") ==
              0);
      REQUIRE(text.find(std::string(sim::to_string(c.code))) != std::string::npos);
      if (!c.key.empty()) REQUIRE(text.find(": " + c.key + ": ") != std::string::npos);
    }
  }
}

TEST_CASE("sequence: a directory without a manifest is manifest_not_found", "[unit]") {
  test::TempDir dir("empty");
  const auto got = sim::read_sequence(dir.path());
  REQUIRE_FALSE(got.has_value());
  REQUIRE(got.error().code == sim::SequenceErrorCode::manifest_not_found);
  REQUIRE(got.error().describe().find("sequence.toml") != std::string::npos);
}
