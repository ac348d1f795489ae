// Tests of the core overflow policy: bounded sequences keep what fits and count the rest.
#include <catch2/catch.hpp>

#include <array>

#include "marvel/core/bounded.hpp"

using namespace marvel::core;

namespace {
struct Point {
  int x = 0;
  int y = 0;
};

// A producer that does not know the capacity of its output.
void produce(int n, Bounded<Point>& out) {
  for (int i = 0; i < n; ++i) out.push(Point{i, -i});
}
}  // namespace

TEST_CASE("Bounded keeps what fits, counts what was dropped, never writes past the end") {
  std::array<Point, 6> storage{};  // only the first 4 are handed out
  Bounded<Point> out(std::span<Point>(storage).first(4));
  produce(10, out);
  REQUIRE(out.size() == 4);
  REQUIRE(out.full());
  REQUIRE(out.dropped() == 6);
  REQUIRE(out[3].x == 3);
  REQUIRE(storage[4].x == 0);  // untouched beyond the capacity
  REQUIRE(storage[5].x == 0);
  out.clear();
  REQUIRE(out.empty());
  REQUIRE(out.dropped() == 6);  // clear keeps the count
  out.reset();
  REQUIRE(out.dropped() == 0);
}

TEST_CASE("Bounded::emplace returns nullptr when full and counts it") {
  FixedVector<Point, 2> v;
  REQUIRE(v.emplace(1, 2) != nullptr);
  REQUIRE(v.emplace(3, 4) != nullptr);
  REQUIRE(v.emplace(5, 6) == nullptr);
  REQUIRE(v.dropped() == 1);
  v.count_dropped(5);
  REQUIRE(v.dropped() == 6);
  v.truncate(1);
  REQUIRE(v.size() == 1);
  REQUIRE(v.items()[0].y == 2);
}

TEST_CASE("FixedVector is usable as a Bounded output and copies keep their own storage") {
  FixedVector<Point, 3> a;
  produce(5, a);
  REQUIRE(a.size() == 3);
  REQUIRE(a.dropped() == 2);
  FixedVector<Point, 3> b = a;
  b[0].x = 99;
  REQUIRE(a[0].x == 0);
  REQUIRE(b.size() == 3);
  REQUIRE(b.dropped() == 2);
  FixedVector<Point, 3> c;
  c = b;
  REQUIRE(c[0].x == 99);
  REQUIRE(c.begin() != b.begin());
  static_assert(FixedVector<Point, 3>::kCapacity == 3);
}

TEST_CASE("Bounded is usable in constant expressions") {
  constexpr auto count = [] {
    std::array<int, 3> s{};
    Bounded<int> b(s);
    for (int i = 0; i < 7; ++i) b.push(i);
    return b.dropped() * 10 + static_cast<std::uint32_t>(b.size());
  }();
  STATIC_REQUIRE(count == 43);
}
