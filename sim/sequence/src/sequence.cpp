// Names of the sequence format's enumerations (manifest spellings).
#include "marvel/sim/sequence/sequence.hpp"

namespace marvel::sim {

std::string_view to_string(AcquisitionMode mode) noexcept {
  switch (mode) {
    case AcquisitionMode::turntable: return "turntable";
    case AcquisitionMode::robot_turning: return "robot-turning";
  }
  return "?";
}

std::optional<AcquisitionMode> parse_acquisition_mode(std::string_view text) noexcept {
  if (text == "turntable") return AcquisitionMode::turntable;
  if (text == "robot-turning") return AcquisitionMode::robot_turning;
  return std::nullopt;
}

}  // namespace marvel::sim
