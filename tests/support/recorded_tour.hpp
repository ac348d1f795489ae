// The recorded thesis tour that the marvel-render tour test renders into the build tree, for
// the tests of programs that replay it (marvel_tour_test in tests/CMakeLists.txt).
#pragma once

#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>

namespace marvel::test {

/// The tour's directory. Without it (the render test has not run) the test reports skipped
/// (exit 77), never passed.
inline std::filesystem::path recorded_tour_or_skip() {
  const std::filesystem::path tour =
      std::filesystem::path(MARVEL_BINARY_DIR) / "var" / "sequences" / "tour";
  if (!std::filesystem::exists(tour / "914" / "visit-12" / "sequence.toml")) {
    WARN("the recorded tour is missing (rendered by the marvel-render tour test)");
    std::exit(77);
  }
  return tour;
}

}  // namespace marvel::test
