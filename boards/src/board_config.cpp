// Names of the enumerations of the board configuration.
#include "marvel/boards/board_config.hpp"

namespace marvel::boards {

std::string_view to_string(AcquisitionMode mode) noexcept {
  switch (mode) {
    case AcquisitionMode::turntable: return "turntable";
    case AcquisitionMode::robot_turning: return "robot-turning";
  }
  return "unknown";
}

}  // namespace marvel::boards
