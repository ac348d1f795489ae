// HAL conformance suite for hal::Storage, run against every storage implementation.
#pragma once

#include <catch2/catch.hpp>

#include <array>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "marvel/hal/storage.hpp"

namespace marvel::conformance {

inline std::vector<std::byte> bytes_of(const std::string& text) {
  std::vector<std::byte> out(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) out[i] = static_cast<std::byte>(text[i]);
  return out;
}

/// Checks the Storage contract on empty stores made by `make` (returns unique_ptr<hal::Storage>).
template <class Factory>
void storage_suite(Factory make) {
  SECTION("storage: a replaced blob reads back byte for byte with its size") {
    auto store = make();
    const auto data = bytes_of("model database v1 \x01\x02\xff");
    REQUIRE(store->replace("models.db", data).has_value());
    const auto size = store->size("models.db");
    REQUIRE(size.has_value());
    REQUIRE(*size == data.size());
    std::vector<std::byte> out(64);
    const auto got = store->read("models.db", out);
    REQUIRE(got.has_value());
    REQUIRE(*got == data.size());
    out.resize(*got);
    REQUIRE(out == data);
  }
  SECTION("storage: replace swaps the whole contents, shorter or longer") {
    auto store = make();
    REQUIRE(store->replace("a", bytes_of("a long first version")).has_value());
    REQUIRE(store->replace("a", bytes_of("short")).has_value());
    std::vector<std::byte> out(64);
    const auto got = store->read("a", out);
    REQUIRE(got.has_value());
    out.resize(*got);
    REQUIRE(out == bytes_of("short"));
  }
  SECTION("storage: an empty blob is a blob") {
    auto store = make();
    REQUIRE(store->replace("empty", {}).has_value());
    REQUIRE(store->size("empty").value() == 0);
  }
  SECTION("storage: missing blobs are not_found; remove is idempotent") {
    auto store = make();
    REQUIRE(store->size("nothing").error() == hal::Error::not_found);
    std::array<std::byte, 4> out{};
    REQUIRE(store->read("nothing", out).error() == hal::Error::not_found);
    REQUIRE(store->remove("nothing").has_value());
    REQUIRE(store->replace("x", bytes_of("1")).has_value());
    REQUIRE(store->remove("x").has_value());
    REQUIRE(store->size("x").error() == hal::Error::not_found);
  }
  SECTION("storage: a buffer too small gives no_space and the blob is kept") {
    auto store = make();
    REQUIRE(store->replace("big", bytes_of("0123456789")).has_value());
    std::array<std::byte, 4> small{};
    REQUIRE(store->read("big", small).error() == hal::Error::no_space);
    REQUIRE(store->size("big").value() == 10);
  }
  SECTION("storage: invalid names are refused") {
    auto store = make();
    for (const char* name : {"", ".hidden", "a/b", "../x", "white space", "tab\t"}) {
      INFO("name: '" << name << "'");
      REQUIRE(store->replace(name, bytes_of("x")).error() == hal::Error::invalid_argument);
      REQUIRE(store->size(name).error() == hal::Error::invalid_argument);
    }
    REQUIRE(store->replace(std::string(65, 'a'), bytes_of("x")).error() ==
            hal::Error::invalid_argument);
  }
}

}  // namespace marvel::conformance
