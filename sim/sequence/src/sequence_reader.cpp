// Reading and validating a sequence manifest (sequence.toml) and the files it names.
#include "marvel/sim/sequence/sequence_reader.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <map>
#include <optional>
#include <span>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>

#include "marvel/hal/config/toml_values.hpp"
#include "marvel/imageio/read.hpp"
#include "marvel/sim/sequence/pfm.hpp"

namespace marvel::sim {
namespace {

using Code = SequenceErrorCode;

using hal::config::closed;
using hal::config::in_quotes;
using hal::config::positive_up_to;
using hal::config::Range;

Code code_of(hal::config::ValueIssue issue) noexcept {
  return hal::config::code_for(issue, {Code::wrong_type, Code::out_of_range, Code::invalid_value});
}

constexpr Range kAngleLimits = hal::config::closed_open(0.0, 360.0);
constexpr Range kReportedAngleLimits = closed(-3600.0, 3600.0);
constexpr Range kPositionLimits = closed(-1e6, 1e6);
constexpr Range kHeadingLimits = closed(-1e4, 1e4);
constexpr std::int64_t kMaxTimestamp = INT64_MAX;
constexpr std::int64_t kMaxImageSide = 16384;

std::string size_mismatch(const std::filesystem::path& full, int width, int height,
                          core::ImageSize rig) {
  std::ostringstream s;
  s << in_quotes(full.string()) << " is " << width << "x" << height << ", the rig's images are "
    << rig.width << "x" << rig.height;
  return s.str();
}

/// Collects the first error; later failures are ignored so the report names the first problem.
class Context {
 public:
  Context(std::string file, std::filesystem::path directory, const ReadSequenceOptions& options)
      : file_(std::move(file)), directory_(std::move(directory)), options_(options) {}

  void fail(Code code, const toml::source_region& at, std::string key, std::string message) {
    if (error_) return;
    error_ = SequenceError{.code = code,
                           .file = file_,
                           .line = std::max<std::uint32_t>(at.begin.line, 1),
                           .column = at.begin.column,
                           .key = std::move(key),
                           .message = std::move(message)};
  }
  [[nodiscard]] bool failed() const noexcept { return error_.has_value(); }
  [[nodiscard]] const std::optional<SequenceError>& error() const noexcept { return error_; }
  [[nodiscard]] const std::filesystem::path& directory() const noexcept { return directory_; }
  [[nodiscard]] const ReadSequenceOptions& options() const noexcept { return options_; }

 private:
  std::string file_;
  std::filesystem::path directory_;
  ReadSequenceOptions options_;
  std::optional<SequenceError> error_;
};

/// Typed, range-checked access to one TOML table whose keys are named `prefix.key`.
class Table {
 public:
  Table(Context& ctx, const toml::table& table, std::string prefix)
      : ctx_(ctx), table_(table), prefix_(std::move(prefix)) {}

  [[nodiscard]] std::string path(std::string_view key) const {
    return prefix_.empty() ? std::string(key) : prefix_ + "." + std::string(key);
  }
  [[nodiscard]] const toml::source_region& where() const noexcept { return table_.source(); }

  /// Fails with unknown_key for the first key (in file order) not in `known`.
  bool only(std::initializer_list<std::string_view> known) {
    const std::span<const std::string_view> allowed(known.begin(), known.size());
    const auto unknown = hal::config::unknown_keys(table_, allowed);
    if (unknown.empty()) return true;
    ctx_.fail(Code::unknown_key, unknown.front()->source(), path(unknown.front()->str()),
              "not a key of this table (known: " + hal::config::joined(allowed) + ")");
    return false;
  }

  [[nodiscard]] const toml::node* node(std::string_view key, bool required) {
    const toml::node* n = table_.get(key);
    if (n == nullptr && required) {
      ctx_.fail(Code::missing_key, table_.source(), path(key), "required key is absent");
    }
    return n;
  }

  std::optional<std::int64_t> integer(std::string_view key, std::int64_t lo, std::int64_t hi,
                                      bool required = true) {
    const toml::node* n = node(key, required);
    if (n == nullptr) return std::nullopt;
    return checked(
        hal::config::integer_value(*n, closed(static_cast<double>(lo), static_cast<double>(hi))),
        *n, key);
  }

  std::optional<double> number(std::string_view key, Range range, bool required = true) {
    const toml::node* n = node(key, required);
    if (n == nullptr) return std::nullopt;
    return checked(hal::config::number_value(*n, range), *n, key);
  }

  std::optional<std::string> string(std::string_view key, bool required, bool allow_empty) {
    const toml::node* n = node(key, required);
    if (n == nullptr) return std::nullopt;
    constexpr Range kAnyLength = closed(0.0, 1e9);
    constexpr Range kNotEmpty = closed(1.0, 1e9);
    return checked(hal::config::string_value(*n, allow_empty ? kAnyLength : kNotEmpty), *n, key);
  }

  const toml::table* table(std::string_view key, bool required) {
    const toml::node* n = node(key, required);
    if (n == nullptr) return nullptr;
    return checked(hal::config::table_value(*n), *n, key).value_or(nullptr);
  }

  /// x_m, y_m, theta_rad: all three or none (then nullopt without error unless `required`).
  std::optional<hal::Pose2> pose(std::string_view x_key, std::string_view y_key,
                                 std::string_view theta_key, bool required) {
    const bool any = table_.contains(x_key) || table_.contains(y_key) || table_.contains(theta_key);
    if (!any && !required) return std::nullopt;
    const auto x = number(x_key, kPositionLimits);
    const auto y = number(y_key, kPositionLimits);
    const auto theta = number(theta_key, kHeadingLimits);
    if (!x || !y || !theta) return std::nullopt;
    return hal::Pose2{.x_m = *x, .y_m = *y, .theta_rad = *theta};
  }

  /// A file name relative to the sequence directory, checked to exist; "" when absent and not
  /// required. `header_check(path)` validates the file's header when the options ask for it.
  template <class HeaderCheck>
  std::string file(std::string_view key, bool required, HeaderCheck&& header_check) {
    const auto name = string(key, required, false);
    if (!name) return {};
    const toml::node* n = table_.get(key);
    const std::filesystem::path relative(*name);
    bool escapes = relative.is_absolute() || name->find('\\') != std::string::npos;
    for (const auto& part : relative) escapes = escapes || part == "..";
    if (escapes) {
      ctx_.fail(Code::invalid_value, n->source(), path(key),
                in_quotes(*name) + " (must be a relative path inside the sequence directory)");
      return {};
    }
    const std::filesystem::path full = ctx_.directory() / relative;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(full, ec)) {
      ctx_.fail(Code::missing_file, n->source(), path(key),
                in_quotes(full.string()) + " not found");
      return {};
    }
    if (ctx_.options().check_image_headers) header_check(full, *n, path(key));
    return *name;
  }

  /// The value, or nullopt after failing with what is wrong with it.
  template <class T>
  std::optional<T> checked(hal::config::ValueResult<T> value, const toml::node& at,
                           std::string_view key) {
    if (value) return std::move(*value);
    ctx_.fail(code_of(value.error().issue), at.source(), path(key),
              std::move(value.error().message));
    return std::nullopt;
  }

 private:
  Context& ctx_;
  const toml::table& table_;
  std::string prefix_;
};

core::StereoRig read_rig(Context& ctx, Table& root) {
  core::StereoRig rig;
  const toml::table* t = root.table("rig", true);
  if (t == nullptr) return rig;
  Table r(ctx, *t, "rig");
  if (!r.only({"image_width_px", "image_height_px", "pixel_width_mm", "pixel_height_mm",
               "focal_length_mm", "baseline_mm", "camera_height_mm", "left_centre_x_px",
               "left_centre_y_px", "right_centre_x_px", "right_centre_y_px"})) {
    return rig;
  }
  rig.image.width = static_cast<int>(r.integer("image_width_px", 1, kMaxImageSide).value_or(0));
  rig.image.height = static_cast<int>(r.integer("image_height_px", 1, kMaxImageSide).value_or(0));
  rig.pixel_width_mm = r.number("pixel_width_mm", positive_up_to(1.0)).value_or(0.0);
  rig.pixel_height_mm = r.number("pixel_height_mm", positive_up_to(1.0)).value_or(0.0);
  rig.focal_length_mm = r.number("focal_length_mm", positive_up_to(1000.0)).value_or(0.0);
  rig.baseline_mm = r.number("baseline_mm", positive_up_to(10000.0)).value_or(0.0);
  rig.camera_height_mm = r.number("camera_height_mm", closed(0.0, 10000.0)).value_or(0.0);
  const double w = rig.image.width, h = rig.image.height;
  rig.left_centre.x_px = r.number("left_centre_x_px", closed(0.0, w)).value_or(0.0);
  rig.left_centre.y_px = r.number("left_centre_y_px", closed(0.0, h)).value_or(0.0);
  rig.right_centre.x_px = r.number("right_centre_x_px", closed(0.0, w)).value_or(0.0);
  rig.right_centre.y_px = r.number("right_centre_y_px", closed(0.0, h)).value_or(0.0);
  return rig;
}

/// Checks an image file's header against the rig size.
auto image_check(Context& ctx, core::ImageSize rig_size) {
  return [&ctx, rig_size](const std::filesystem::path& full, const toml::node& at,
                          const std::string& key) {
    const auto info = imageio::read_image_info(full);
    if (!info) {
      ctx.fail(Code::bad_image, at.source(), key, info.error().describe());
      return;
    }
    if (info->width != rig_size.width || info->height != rig_size.height) {
      ctx.fail(Code::inconsistent, at.source(), key,
               size_mismatch(full, info->width, info->height, rig_size));
    }
  };
}

/// Checks a PFM ground-truth file's header against the rig size.
auto pfm_check(Context& ctx, core::ImageSize rig_size) {
  return [&ctx, rig_size](const std::filesystem::path& full, const toml::node& at,
                          const std::string& key) {
    const auto info = read_pfm_info(full);
    if (!info) {
      ctx.fail(Code::bad_image, at.source(), key, info.error().describe());
      return;
    }
    if (info->width != rig_size.width || info->height != rig_size.height) {
      ctx.fail(Code::inconsistent, at.source(), key,
               size_mismatch(full, info->width, info->height, rig_size));
    }
  };
}

SequenceView read_view(Context& ctx, const toml::table& t, std::size_t position,
                       core::ImageSize rig_size, std::int64_t view_count) {
  SequenceView view;
  Table v(ctx, t, "view[" + std::to_string(position) + "]");
  if (!v.only({"index", "commanded_angle_deg", "reported_angle_deg", "left_timestamp_ns",
               "right_timestamp_ns", "left_image", "right_image", "odometry", "truth"})) {
    return view;
  }
  view.index = static_cast<int>(
      v.integer("index", 0, std::max<std::int64_t>(view_count - 1, 0)).value_or(0));
  view.commanded_angle_deg = v.number("commanded_angle_deg", kAngleLimits).value_or(0.0);
  view.reported_angle_deg = v.number("reported_angle_deg", kReportedAngleLimits).value_or(0.0);
  view.left_timestamp_ns =
      static_cast<std::uint64_t>(v.integer("left_timestamp_ns", 0, kMaxTimestamp).value_or(0));
  view.right_timestamp_ns =
      static_cast<std::uint64_t>(v.integer("right_timestamp_ns", 0, kMaxTimestamp).value_or(0));
  view.left_image = v.file("left_image", true, image_check(ctx, rig_size));
  view.right_image = v.file("right_image", true, image_check(ctx, rig_size));

  if (const toml::table* o = v.table("odometry", false)) {
    Table odo(ctx, *o, v.path("odometry"));
    if (odo.only({"timestamp_ns", "x_m", "y_m", "theta_rad", "increment_x_m", "increment_y_m",
                  "increment_theta_rad"})) {
      ViewOdometry record;
      record.timestamp_ns =
          static_cast<std::uint64_t>(odo.integer("timestamp_ns", 0, kMaxTimestamp).value_or(0));
      record.pose = odo.pose("x_m", "y_m", "theta_rad", true).value_or(hal::Pose2{});
      record.increment = odo.pose("increment_x_m", "increment_y_m", "increment_theta_rad", true)
                             .value_or(hal::Pose2{});
      view.odometry = record;
    }
  }
  if (const toml::table* tt = v.table("truth", false)) {
    Table truth(ctx, *tt, v.path("truth"));
    if (truth.only({"x_m", "y_m", "theta_rad", "angle_deg", "left_disparity", "left_depth"})) {
      view.truth.rig_pose = truth.pose("x_m", "y_m", "theta_rad", false);
      view.truth.angle_deg = truth.number("angle_deg", kReportedAngleLimits, false);
      view.truth.left_disparity_file =
          truth.file("left_disparity", false, pfm_check(ctx, rig_size));
      view.truth.left_depth_file = truth.file("left_depth", false, pfm_check(ctx, rig_size));
    }
  }
  return view;
}

SequenceResult<Sequence> parse_manifest(const std::string& text, const std::string& file,
                                        const std::filesystem::path& directory,
                                        const ReadSequenceOptions& options) {
  toml::table doc;
  try {
    doc = toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    return std::unexpected(SequenceError{.code = Code::parse_error,
                                         .file = file,
                                         .line = e.source().begin.line,
                                         .column = e.source().begin.column,
                                         .key = {},
                                         .message = std::string(e.description())});
  }
  Context ctx(file, directory, options);
  Table root(ctx, doc, "");

  // The version first: a newer file may use keys this reader does not know.
  const toml::node* version = doc.get("format_version");
  if (version == nullptr || version->as_integer() == nullptr ||
      version->as_integer()->get() != kSequenceFormatVersion) {
    const std::string found = version == nullptr ? "absent"
                              : version->as_integer() == nullptr
                                  ? std::string(hal::config::type_phrase(*version))
                                  : std::to_string(version->as_integer()->get());
    ctx.fail(Code::unsupported_version, version ? version->source() : doc.source(),
             "format_version", found + " (this reader reads format_version = 1)");
    return std::unexpected(*ctx.error());
  }
  if (!root.only({"format_version", "description", "source", "mode", "view_count", "rig",
                  "calibration", "truth", "view"})) {
    return std::unexpected(*ctx.error());
  }

  Sequence seq;
  seq.directory = directory;
  SequenceHeader& h = seq.header;
  h.description = root.string("description", true, true).value_or("");
  h.source = root.string("source", true, false).value_or("");
  if (const auto mode = root.string("mode", true, false)) {
    if (const auto parsed = parse_acquisition_mode(*mode)) {
      h.mode = *parsed;
    } else {
      ctx.fail(Code::invalid_value, doc.get("mode")->source(), "mode",
               in_quotes(*mode) + " (must be \"turntable\" or \"robot-turning\")");
    }
  }
  const std::int64_t view_count = root.integer("view_count", 1, kMaxSequenceViews).value_or(0);
  h.rig = read_rig(ctx, root);
  if (const toml::table* c = root.table("calibration", true)) {
    Table cal(ctx, *c, "calibration");
    if (cal.only({"reference"}))
      h.calibration_reference = cal.string("reference", true, false).value_or("");
  }
  if (const toml::table* t = root.table("truth", false)) {
    Table truth(ctx, *t, "truth");
    if (truth.only({"room", "x_m", "y_m", "theta_rad"})) {
      VisitTruth visit;
      visit.room = truth.string("room", false, false).value_or("");
      visit.pose = truth.pose("x_m", "y_m", "theta_rad", false);
      h.visit_truth = visit;
    }
  }
  if (ctx.failed()) return std::unexpected(*ctx.error());

  const toml::node* views_node = root.node("view", true);
  if (views_node == nullptr) return std::unexpected(*ctx.error());
  if (!views_node->is_array_of_tables()) {
    ctx.fail(Code::wrong_type, views_node->source(), "view",
             "expected an array of [[view]] tables, got " +
                 std::string(hal::config::type_phrase(*views_node)));
    return std::unexpected(*ctx.error());
  }
  const toml::array& array = *views_node->as_array();
  if (static_cast<std::int64_t>(array.size()) != view_count) {
    ctx.fail(Code::view_count_mismatch, doc.get("view_count")->source(), "view_count",
             std::to_string(view_count) + " but the file has " + std::to_string(array.size()) +
                 " [[view]] tables");
    return std::unexpected(*ctx.error());
  }

  std::map<int, std::uint32_t> first_line_of_index;
  std::vector<std::uint32_t> line_of_position;
  for (std::size_t i = 0; i < array.size() && !ctx.failed(); ++i) {
    const toml::table& t = *array[i].as_table();
    SequenceView view = read_view(ctx, t, i, h.rig.image, view_count);
    if (ctx.failed()) break;
    const toml::node* index_node = t.get("index");
    const auto [it, inserted] =
        first_line_of_index.emplace(view.index, index_node->source().begin.line);
    if (!inserted) {
      ctx.fail(
          Code::duplicate_index, index_node->source(), "view[" + std::to_string(i) + "].index",
          std::to_string(view.index) + " (first used at line " + std::to_string(it->second) + ")");
      break;
    }
    if (!seq.views.empty() && view.odometry.has_value() != seq.views.front().odometry.has_value()) {
      ctx.fail(Code::inconsistent, t.source(), "view[" + std::to_string(i) + "].odometry",
               "odometry must be given in every view or in none");
      break;
    }
    seq.views.push_back(std::move(view));
    line_of_position.push_back(t.source().begin.line);
  }
  if (ctx.failed()) return std::unexpected(*ctx.error());

  // Unique indices in [0, view_count) with view_count entries: a permutation. Sort by index.
  std::vector<std::size_t> order(seq.views.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return seq.views[a].index < seq.views[b].index; });
  std::vector<SequenceView> sorted;
  sorted.reserve(seq.views.size());
  for (std::size_t k = 0; k < order.size(); ++k) {
    const SequenceView& v = seq.views[order[k]];
    if (!sorted.empty() && v.left_timestamp_ns < sorted.back().left_timestamp_ns) {
      ctx.fail(Code::inconsistent, array[order[k]].as_table()->get("left_timestamp_ns")->source(),
               "view[" + std::to_string(order[k]) + "].left_timestamp_ns",
               std::to_string(v.left_timestamp_ns) + " is earlier than view index " +
                   std::to_string(sorted.back().index) + "'s " +
                   std::to_string(sorted.back().left_timestamp_ns) +
                   " (timestamps must not decrease with the index)");
      return std::unexpected(*ctx.error());
    }
    sorted.push_back(v);
  }
  seq.views = std::move(sorted);
  return seq;
}

}  // namespace

SequenceResult<Sequence> read_sequence_manifest(const std::filesystem::path& manifest,
                                                const std::filesystem::path& directory,
                                                const ReadSequenceOptions& options) {
  const std::string file = manifest.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(manifest, ec)) {
    return std::unexpected(SequenceError{.code = Code::manifest_not_found,
                                         .file = file,
                                         .line = 0,
                                         .column = 0,
                                         .key = {},
                                         .message = "no manifest (not a complete sequence)"});
  }
  std::ifstream in(manifest, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in && !in.eof()) {
    return std::unexpected(SequenceError{.code = Code::manifest_not_found,
                                         .file = file,
                                         .line = 0,
                                         .column = 0,
                                         .key = {},
                                         .message = "cannot read the manifest"});
  }
  return parse_manifest(text, file, directory, options);
}

SequenceResult<Sequence> read_sequence(const std::filesystem::path& directory,
                                       const ReadSequenceOptions& options) {
  return read_sequence_manifest(directory / kManifestFileName, directory, options);
}

}  // namespace marvel::sim
