// The boot report: what the firmware prints about its board before the main loop starts.
#pragma once

#include <iosfwd>
#include <string_view>

#include "core_arenas.hpp"
#include "marvel/boards/board_config.hpp"

namespace marvel::firmware {

/// Writes the boot report of `board` to `out`: board, rig geometry with derived figures (field
/// of view, depth at 1 px disparity, Table 2.1 depth uncertainty), acquisition, grid, capacity
/// profile, the static core arena `arena` of that profile, stage budgets, the [buses] (kind,
/// interface or tty, and the devices on each) and the devices. Plain
/// text, one item per line, "name  value" columns. `version` heads the report.
void write_boot_report(std::ostream& out, std::string_view version,
                       const boards::BoardConfig& board, const ArenaInfo& arena);

/// Writes the board-file key reference (boards::board_schema()) to `out`, one key per line.
void write_schema_reference(std::ostream& out);

}  // namespace marvel::firmware
