// Tests of the HAL's shared pieces: error names and the blob-name rule.
#include <catch2/catch.hpp>

#include <set>
#include <string>

#include "marvel/hal/error.hpp"
#include "marvel/hal/storage.hpp"

using namespace marvel;

TEST_CASE("every HAL error has a distinct name") {
  std::set<std::string> names;
  for (int e = 0; e <= static_cast<int>(hal::Error::closed); ++e) {
    const std::string name(hal::to_string(static_cast<hal::Error>(e)));
    REQUIRE(name != "unknown");
    names.insert(name);
  }
  REQUIRE(names.size() == static_cast<std::size_t>(hal::Error::closed) + 1);
}

TEST_CASE("blob names") {
  REQUIRE(hal::is_valid_blob_name("models.db"));
  REQUIRE(hal::is_valid_blob_name("room-914_v2.bin"));
  REQUIRE_FALSE(hal::is_valid_blob_name(""));
  REQUIRE_FALSE(hal::is_valid_blob_name(".tmp"));
  REQUIRE_FALSE(hal::is_valid_blob_name("a/b"));
  REQUIRE_FALSE(hal::is_valid_blob_name(std::string(65, 'x')));
  REQUIRE(hal::is_valid_blob_name(std::string(64, 'x')));
}
