// Reading and validating board files (boards/<name>/board.toml) into a BoardConfig.
#pragma once

#include <expected>
#include <filesystem>
#include <string>
#include <string_view>

#include "marvel/boards/board_config.hpp"
#include "marvel/boards/board_error.hpp"

namespace marvel::boards {

/// Loads `<board_dir>/board.toml`. The schema (keys, types, units, ranges) is listed by
/// board_schema() and documented in boards/host-sim/board.toml.
///
/// Checks, and which error comes back: the file must exist (file_not_found) and be TOML
/// (parse_error, toml++'s line and column). Then every table and key is checked against the
/// schema: unknown keys, wrong types, missing required keys, out-of-range and invalid values.
/// All of these are collected and one is returned: errors about keys present in the file come
/// before missing-key errors (a misspelt key gives both; the misspelling is the cause), and
/// within each group the earliest in the file (by line, then column). A missing key is placed
/// at the header of its enclosing table (line 1 for a missing top-level table). Only a file that
/// passes the schema is checked for consistency between values, in this order, and the first
/// failure is returned (code inconsistent):
///   1. rig.capture size == rig image size x averaging;
///   2. image centres inside the processing image;
///   3. rig image size <= the capacity profile's max image size (width, then height);
///   4. acquisition.views <= the profile's max_views;
///   5. acquisition.views x acquisition.step_angle_deg == 360 deg (to 1e-6 deg);
///   6. devices.sequence present if any device is a replay device;
///   7. distinct nodes, lines and CAN ids within one device.
/// Only the first error is reported. Deterministic: the same file gives the same error.
[[nodiscard]] std::expected<BoardConfig, BoardError> load_board(
    const std::filesystem::path& board_dir);

/// As load_board, for board text already in memory: `file` names it in errors and becomes
/// BoardConfig::file, `board_dir` is what relative paths resolve against.
[[nodiscard]] std::expected<BoardConfig, BoardError> parse_board(
    std::string_view text, const std::filesystem::path& file,
    const std::filesystem::path& board_dir);

}  // namespace marvel::boards
