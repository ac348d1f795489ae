// `marvel --acquire`: one 360-degree acquisition through the board's real devices, saved as PGM.
#pragma once

#include <filesystem>
#include <iosfwd>

#include "marvel/boards/board_config.hpp"

namespace marvel::firmware {

/// Exit codes of an acquisition.
enum AcquireExit : int {
  kAcquireOk = 0,
  kAcquireFailed = 1,     ///< Homing, a move, a capture or writing the output failed.
  kAcquireNoDevices = 3,  ///< A device did not open (its board key is named).
};

/// Opens the board's devices, homes the turntable, visits the board's views (views x
/// step_angle_deg from 0), captures one stereo pair at each and writes
/// `out_dir`/view-NN-left.pgm, view-NN-right.pgm and acquisition.toml (board, devices, per view
/// commanded and reported angle, timestamps, pair sequence and dropped frames, the odometry pose
/// when the board has odometry, camera counters). The views are acquired by one Acquisition
/// (acquisition.hpp), whose loop allocates nothing; files are written after it. Prints the
/// devices used and one line per view to `out`; a failure prints one typed line to `err`
/// ("marvel: acquire: view 3 (135 deg): capture: timeout (...)") and returns its AcquireExit.
int run_acquire(const boards::BoardConfig& board, const std::filesystem::path& out_dir,
                std::ostream& out, std::ostream& err);

}  // namespace marvel::firmware
