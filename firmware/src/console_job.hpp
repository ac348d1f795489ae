// The firmware's console job: the mission commanded line by line over the board's console.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <ostream>

#include "marvel/boards/board_config.hpp"
#include "marvel/drivers/service_notifier.hpp"

namespace marvel::firmware {

struct ConsoleOptions {
  std::filesystem::path tour;  ///< A recorded tour to replay; empty: the board's, if any.
  std::optional<std::size_t> max_visits;
  bool fresh = false;  ///< Start from an empty database (the saved one is replaced).
  /// The service manager (systemd): told when the console serves, each visit's line, and kept
  /// alive while idle and during visits. Null: nobody to tell.
  drivers::ServiceNotifier* service = nullptr;
};

/// Opens the board's console ([devices.console]: stdio, a serial tty, or ISO-TP on a CAN bus)
/// and serves commands on it until `quit` or the link closes. Visits come from the recorded
/// tour when the board has one (or `options.tour` names one) and otherwise from the board's
/// own devices, opened at start. `out` gets the boot lines before the console starts, `err`
/// what prevents it from starting. Returns 0 when the session ended normally, 1 when the
/// link failed or the saved database cannot be loaded, 2 for a board that cannot run it.
int run_console(const boards::BoardConfig& board, const ConsoleOptions& options, std::ostream& out,
                std::ostream& err);

}  // namespace marvel::firmware
