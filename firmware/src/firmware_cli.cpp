// The marvel command line: parses options, loads the board, prints the boot report.
#include "firmware_cli.hpp"

#include <ostream>
#include <string>

#include <CLI/CLI.hpp>

#include "acquire.hpp"
#include "boot_report.hpp"
#include "console_job.hpp"
#include "core_arenas.hpp"
#include "marvel/boards/board_loader.hpp"
#include "tour.hpp"

#ifndef MARVEL_VERSION
#error "MARVEL_VERSION must be defined by the build (CMake PROJECT_VERSION)"
#endif

namespace marvel::firmware {

int run(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  CLI::App app{"MARVEL robot firmware: room recognition from stereo vision (Braunegg 1990)",
               "marvel"};
  std::string board_dir;
  app.add_option("--board", board_dir, "Board directory holding board.toml, e.g. boards/host-sim")
      ->required();
  app.set_version_flag("--version", std::string("marvel ") + MARVEL_VERSION);
  app.add_flag_callback(
      "--schema",
      [&out] {
        write_schema_reference(out);
        throw CLI::Success();
      },
      "Print the board.toml key reference and exit");
  std::string acquire_dir;
  app.add_option("--acquire", acquire_dir,
                 "Home the turntable, capture a stereo pair at every view through the board's "
                 "devices and write them as PGM with a manifest into this directory");
  bool report_only = false;
  app.add_flag("--report", report_only, "Print the boot report and exit (no main job)");
  TourOptions tour;
  std::string tour_dir;
  app.add_option("--tour", tour_dir,
                 "Recorded tour to replay (default: the board's [devices.sequence] directory)");
  std::size_t max_visits = 0;
  app.add_option("--visits", max_visits, "Replay at most this many visits of the tour")
      ->check(CLI::PositiveNumber);
  app.add_flag("--fresh", tour.fresh,
               "Start from an empty model database (the saved one is replaced at the first save)");
  bool console = false;
  app.add_flag("--console", console,
               "After the boot report, serve operator commands on the board's [devices.console] "
               "(stdio, serial or CAN) instead of running the whole tour")
      ->excludes("--acquire")
      ->excludes("--report");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e, out, err);
    return code == 0 ? kExitOk : kExitUsageError;
  }

  const auto board = boards::load_board(board_dir);
  if (!board) {
    err << board.error().describe() << '\n';
    return kExitConfigError;
  }
  const auto arena = core_arena_info(board->capacity->name);
  if (!arena) {
    err << "marvel: no static arena compiled for profile " << board->capacity->name << '\n';
    return kExitInternalError;
  }
  write_boot_report(out, MARVEL_VERSION, *board, *arena);
  if (!acquire_dir.empty()) return run_acquire(*board, acquire_dir, out, err);
  if (report_only) return kExitOk;
  // Run as a service (systemd Type=notify): readiness, status and the watchdog's keep-alive.
  auto service = drivers::ServiceNotifier::open(drivers::ServiceEnvironment::current());
  if (!service) {
    err << "marvel: service manager: " << service.error() << "; it is not notified\n";
    service = drivers::ServiceNotifier{};
  }
  int code = 0;
  if (console) {
    ConsoleOptions options;
    options.tour = tour_dir;
    if (max_visits > 0) options.max_visits = max_visits;
    options.fresh = tour.fresh;
    options.service = &*service;
    code = run_console(*board, options, out, err);
  } else {
    // The main job: the mission over the recorded tour through the replay devices.
    tour.tour = tour_dir;
    if (max_visits > 0) tour.max_visits = max_visits;
    tour.service = &*service;
    code = run_tour(*board, tour, out, err);
  }
  (void)service->stopping();
  return code == 0 ? kExitOk : code == 2 ? kExitConfigError : kExitRuntimeError;
}

}  // namespace marvel::firmware
