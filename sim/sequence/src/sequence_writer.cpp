// Writing a sequence directory: image files as views are added, the manifest atomically last.
#include "marvel/sim/sequence/sequence_writer.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <span>
#include <system_error>
#include <utility>

#include "file_util.hpp"
#include "marvel/imageio/write.hpp"
#include "marvel/sim/sequence/pfm.hpp"
#include "marvel/sim/sequence/sequence_reader.hpp"

namespace marvel::sim {
namespace {

using Code = SequenceErrorCode;

SequenceError writer_error(Code code, const std::filesystem::path& file, std::string key,
                           std::string message) {
  return SequenceError{.code = code,
                       .file = file.string(),
                       .line = 0,
                       .column = 0,
                       .key = std::move(key),
                       .message = std::move(message)};
}

/// Shortest text that reads back as the same double, always a TOML float ("1.0", "2.5e-07").
std::string toml_float(double v) {
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, ec == std::errc{} ? end : buf);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

/// A TOML basic string with quotes, backslashes and control characters escaped.
std::string toml_string(std::string_view text) {
  std::string out = "\"";
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (u < 0x20 || u == 0x7f) {
          char esc[8];
          std::snprintf(esc, sizeof esc, "\\u%04X", static_cast<unsigned>(u));
          out += esc;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

void line(std::string& out, std::string_view key, const std::string& value) {
  out += key;
  out += " = ";
  out += value;
  out += '\n';
}

bool finite(const hal::Pose2& p) {
  return std::isfinite(p.x_m) && std::isfinite(p.y_m) && std::isfinite(p.theta_rad);
}

bool safe_file_name(const std::string& name) {
  if (name.empty() || name.find('\\') != std::string::npos) return false;
  const std::filesystem::path p(name);
  if (p.is_absolute()) return false;
  for (const auto& part : p) {
    if (part == ".." || part == ".") return false;
  }
  return !p.has_parent_path();  // one file in the sequence directory
}

std::string view_file(int index, std::string_view what, std::string_view ext) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "view-%03d-%.*s.%.*s", index, static_cast<int>(what.size()),
                what.data(), static_cast<int>(ext.size()), ext.data());
  return buf;
}

}  // namespace

std::string format_manifest(const SequenceHeader& header, const std::vector<SequenceView>& views) {
  std::string out;
  out += "# MARVEL recorded stereo sequence; format: docs/sequence-format.md\n";
  line(out, "format_version", std::to_string(kSequenceFormatVersion));
  line(out, "description", toml_string(header.description));
  line(out, "source", toml_string(header.source));
  line(out, "mode", toml_string(to_string(header.mode)));
  line(out, "view_count", std::to_string(views.size()));

  const core::StereoRig& rig = header.rig;
  out += "\n[rig]\n";
  line(out, "image_width_px", std::to_string(rig.image.width));
  line(out, "image_height_px", std::to_string(rig.image.height));
  line(out, "pixel_width_mm", toml_float(rig.pixel_width_mm));
  line(out, "pixel_height_mm", toml_float(rig.pixel_height_mm));
  line(out, "focal_length_mm", toml_float(rig.focal_length_mm));
  line(out, "baseline_mm", toml_float(rig.baseline_mm));
  line(out, "camera_height_mm", toml_float(rig.camera_height_mm));
  line(out, "left_centre_x_px", toml_float(rig.left_centre.x_px));
  line(out, "left_centre_y_px", toml_float(rig.left_centre.y_px));
  line(out, "right_centre_x_px", toml_float(rig.right_centre.x_px));
  line(out, "right_centre_y_px", toml_float(rig.right_centre.y_px));

  out += "\n[calibration]\n";
  line(out, "reference", toml_string(header.calibration_reference));

  if (header.visit_truth) {
    out += "\n[truth]\n";
    if (!header.visit_truth->room.empty()) line(out, "room", toml_string(header.visit_truth->room));
    if (const auto& p = header.visit_truth->pose) {
      line(out, "x_m", toml_float(p->x_m));
      line(out, "y_m", toml_float(p->y_m));
      line(out, "theta_rad", toml_float(p->theta_rad));
    }
  }

  for (const SequenceView& v : views) {
    out += "\n[[view]]\n";
    line(out, "index", std::to_string(v.index));
    line(out, "commanded_angle_deg", toml_float(v.commanded_angle_deg));
    line(out, "reported_angle_deg", toml_float(v.reported_angle_deg));
    line(out, "left_timestamp_ns", std::to_string(v.left_timestamp_ns));
    line(out, "right_timestamp_ns", std::to_string(v.right_timestamp_ns));
    line(out, "left_image", toml_string(v.left_image));
    line(out, "right_image", toml_string(v.right_image));
    if (const auto& o = v.odometry) {
      out += "[view.odometry]\n";
      line(out, "timestamp_ns", std::to_string(o->timestamp_ns));
      line(out, "x_m", toml_float(o->pose.x_m));
      line(out, "y_m", toml_float(o->pose.y_m));
      line(out, "theta_rad", toml_float(o->pose.theta_rad));
      line(out, "increment_x_m", toml_float(o->increment.x_m));
      line(out, "increment_y_m", toml_float(o->increment.y_m));
      line(out, "increment_theta_rad", toml_float(o->increment.theta_rad));
    }
    if (!v.truth.empty()) {
      out += "[view.truth]\n";
      if (const auto& p = v.truth.rig_pose) {
        line(out, "x_m", toml_float(p->x_m));
        line(out, "y_m", toml_float(p->y_m));
        line(out, "theta_rad", toml_float(p->theta_rad));
      }
      if (v.truth.angle_deg) line(out, "angle_deg", toml_float(*v.truth.angle_deg));
      if (!v.truth.left_disparity_file.empty()) {
        line(out, "left_disparity", toml_string(v.truth.left_disparity_file));
      }
      if (!v.truth.left_depth_file.empty()) {
        line(out, "left_depth", toml_string(v.truth.left_depth_file));
      }
    }
  }
  return out;
}

SequenceResult<SequenceWriter> SequenceWriter::create(std::filesystem::path directory,
                                                      SequenceHeader header,
                                                      SequenceWriterOptions options) {
  const core::StereoRig& rig = header.rig;
  if (rig.image.width <= 0 || rig.image.height <= 0 || header.source.empty() ||
      header.calibration_reference.empty() || !std::isfinite(rig.pixel_width_mm) ||
      !std::isfinite(rig.pixel_height_mm) || !std::isfinite(rig.focal_length_mm) ||
      !std::isfinite(rig.baseline_mm) || !std::isfinite(rig.camera_height_mm)) {
    return std::unexpected(writer_error(Code::invalid_argument, directory, "",
                                        "the header needs a rig image size, finite rig values, "
                                        "a source and a calibration reference"));
  }
  std::error_code ec;
  std::filesystem::create_directories(directory, ec);
  if (ec) {
    return std::unexpected(writer_error(Code::io_error, directory, "", ec.message()));
  }
  if (std::filesystem::exists(directory / kManifestFileName, ec)) {
    return std::unexpected(writer_error(Code::already_exists, directory / kManifestFileName, "",
                                        "the directory already holds a sequence"));
  }
  return SequenceWriter(std::move(directory), std::move(header), options);
}

SequenceResult<void> SequenceWriter::add_view(SequenceView view, const SequenceViewImages& images) {
  const std::string key = "view[" + std::to_string(views_.size()) + "]";
  const auto bad = [&](std::string message) {
    return std::unexpected(
        writer_error(Code::invalid_argument, directory_, key, std::move(message)));
  };
  if (finished_) return bad("finish() was already called");
  if (views_.size() >= static_cast<std::size_t>(kMaxSequenceViews)) return bad("too many views");
  if (view.index != static_cast<int>(views_.size())) {
    return bad("index " + std::to_string(view.index) + " (views are added in order; expected " +
               std::to_string(views_.size()) + ")");
  }
  const core::ImageSize size = header_.rig.image;
  if (images.left.size() != size || images.right.size() != size)
    return bad("image size is not the rig's");
  const bool has_disparity = !images.left_disparity.empty();
  const bool has_depth = !images.left_depth_mm.empty();
  if ((has_disparity && images.left_disparity.size() != size) ||
      (has_depth && images.left_depth_mm.size() != size)) {
    return bad("ground-truth image size is not the rig's");
  }
  if (!std::isfinite(view.commanded_angle_deg) || !std::isfinite(view.reported_angle_deg) ||
      (view.odometry && (!finite(view.odometry->pose) || !finite(view.odometry->increment))) ||
      (view.truth.rig_pose && !finite(*view.truth.rig_pose)) ||
      (view.truth.angle_deg && !std::isfinite(*view.truth.angle_deg))) {
    return bad("non-finite metadata");
  }
  if (!views_.empty() && view.odometry.has_value() != views_.front().odometry.has_value()) {
    return bad("odometry must be given in every view or in none");
  }
  const std::string_view ext = options_.image_format == SequenceImageFormat::png ? "png" : "pgm";
  if (view.left_image.empty()) view.left_image = view_file(view.index, "left", ext);
  if (view.right_image.empty()) view.right_image = view_file(view.index, "right", ext);
  if (has_disparity && view.truth.left_disparity_file.empty()) {
    view.truth.left_disparity_file = view_file(view.index, "left-disparity", "pfm");
  }
  if (has_depth && view.truth.left_depth_file.empty()) {
    view.truth.left_depth_file = view_file(view.index, "left-depth", "pfm");
  }
  for (const std::string* name : {&view.left_image, &view.right_image,
                                  &view.truth.left_disparity_file, &view.truth.left_depth_file}) {
    if (!name->empty() && !safe_file_name(*name)) {
      std::string message = *name;
      message += " is not a plain file name";
      return bad(std::move(message));
    }
  }
  if ((!has_disparity && !view.truth.left_disparity_file.empty()) ||
      (!has_depth && !view.truth.left_depth_file.empty())) {
    return bad("a ground-truth file name without its image");
  }

  const auto write_grey = [&](const std::string& name,
                              core::ConstImageU8 image) -> SequenceResult<void> {
    const auto bytes = options_.image_format == SequenceImageFormat::png
                           ? imageio::encode_png(image)
                           : imageio::encode_pgm(image);
    if (!bytes) {
      return std::unexpected(
          writer_error(Code::io_error, directory_ / name, key, bytes.error().describe()));
    }
    const std::string failure = detail::write_file_synced(
        directory_ / name, std::as_bytes(std::span(*bytes)), options_.durable);
    if (!failure.empty()) {
      return std::unexpected(writer_error(Code::io_error, directory_ / name, key, failure));
    }
    return {};
  };
  if (auto r = write_grey(view.left_image, images.left); !r) return r;
  if (auto r = write_grey(view.right_image, images.right); !r) return r;
  if (has_disparity) {
    if (auto r = write_pfm(directory_ / view.truth.left_disparity_file, images.left_disparity,
                           options_.durable);
        !r) {
      return r;
    }
  }
  if (has_depth) {
    if (auto r = write_pfm(directory_ / view.truth.left_depth_file, images.left_depth_mm,
                           options_.durable);
        !r) {
      return r;
    }
  }
  views_.push_back(std::move(view));
  return {};
}

SequenceResult<Sequence> SequenceWriter::finish() {
  if (finished_ || views_.empty()) {
    return std::unexpected(writer_error(Code::invalid_argument, directory_, "",
                                        finished_ ? "finish() was already called" : "no views"));
  }
  const std::string text = format_manifest(header_, views_);
  const std::filesystem::path temp = directory_ / (std::string(kManifestFileName) + ".tmp");
  const std::filesystem::path manifest = directory_ / kManifestFileName;
  if (const std::string failure =
          detail::write_file_synced(temp, std::as_bytes(std::span(text)), options_.durable);
      !failure.empty()) {
    return std::unexpected(writer_error(Code::io_error, temp, "", failure));
  }
  auto check = read_sequence_manifest(temp, directory_);
  std::error_code ec;
  if (!check) {
    std::filesystem::remove(temp, ec);
    return std::unexpected(check.error());
  }
  std::filesystem::rename(temp, manifest, ec);
  if (ec) {
    std::filesystem::remove(temp, ec);
    return std::unexpected(writer_error(Code::io_error, manifest, "", ec.message()));
  }
  if (const std::string failure = options_.durable ? detail::sync_directory(directory_) : "";
      !failure.empty()) {
    return std::unexpected(writer_error(Code::io_error, directory_, "", failure));
  }
  finished_ = true;
  return std::move(*check);
}

}  // namespace marvel::sim
