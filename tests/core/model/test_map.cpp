// Topological map tests: traversals, neighbours for candidate selection, capacity.
#include "marvel/core/model/topological_map.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "model_test_support.hpp"

using namespace marvel::core;
using namespace marvel::core::model;
using namespace marvel::test::model;

namespace {

std::vector<ModelId> neighbours_of(const TopologicalMap& map, ModelId id) {
  FixedVector<ModelId, 8> out;
  map.neighbours(id, out);
  return {out.begin(), out.end()};
}

}  // namespace

TEST_CASE("map: traversals make connections, neighbours are both directions, each once",
          "[model][map]") {
  // The corridor (1) connects to Rooms 913 (2), 914 (3) and 915 (4); 914 also opens into 915.
  FixedTopologicalMap<kSmall> map;
  REQUIRE(map.record_traversal(1, 2, Displacement{.dx_ft = 0.5, .dy_ft = 9.0, .dtheta_rad = 1.5}));
  REQUIRE(map.record_traversal(2, 1, std::nullopt));
  REQUIRE(map.record_traversal(1, 3, std::nullopt));
  REQUIRE(map.record_traversal(4, 1, std::nullopt));
  REQUIRE(map.record_traversal(3, 4, std::nullopt));
  REQUIRE(map.record_traversal(1, 2, Displacement{.dx_ft = 0.7, .dy_ft = 8.5, .dtheta_rad = 1.4}));
  CHECK(map.size() == 5);
  CHECK(neighbours_of(map, 1) == std::vector<ModelId>{2, 3, 4});
  CHECK(neighbours_of(map, 3) == std::vector<ModelId>{1, 4});
  CHECK(neighbours_of(map, 2) == std::vector<ModelId>{1});
  CHECK(neighbours_of(map, 9).empty());
  const MapEdge* e = map.find(1, 2);
  REQUIRE(e != nullptr);
  CHECK(e->traversals == 2);
  CHECK(e->displacements == 2);
  CHECK(e->displacement.dx_ft == 0.7);  // the latest
  CHECK(map.find(2, 1)->displacements == 0);
  CHECK(map.find(3, 1) == nullptr);
  // Edges are kept in (from, to) order.
  std::vector<std::pair<ModelId, ModelId>> order;
  for (const MapEdge& x : map.edges()) order.emplace_back(x.from, x.to);
  CHECK(std::is_sorted(order.begin(), order.end()));
  // Removing a place removes its connections.
  CHECK(map.remove_place(1) == 4);
  CHECK(neighbours_of(map, 3) == std::vector<ModelId>{4});
  CHECK(map.size() == 1);
}

TEST_CASE("map: neighbour overflow is counted by the output", "[model][map]") {
  FixedTopologicalMap<kSmall> map;
  for (ModelId to = 2; to <= 6; ++to) REQUIRE(map.record_traversal(1, to, std::nullopt));
  FixedVector<ModelId, 3> out;
  map.neighbours(1, out);
  CHECK(out.size() == 3);
  CHECK(out.dropped() == 2);
}

TEST_CASE("map: capacity and invalid traversals are refused and counted", "[model][map]") {
  FixedTopologicalMap<kSmall> map;  // 8 edges
  for (ModelId to = 2; to <= 9; ++to) REQUIRE(map.record_traversal(1, to, std::nullopt));
  CHECK(map.record_traversal(1, 10, std::nullopt).error() == Error::capacity_exceeded);
  CHECK(map.stats().refused_full == 1);
  REQUIRE(map.record_traversal(1, 9, std::nullopt));  // an existing connection still counts
  CHECK(map.find(1, 9)->traversals == 2);
  CHECK(map.record_traversal(3, 3, std::nullopt).error() == Error::invalid_argument);
  CHECK(map.record_traversal(kNoModel, 3, std::nullopt).error() == Error::invalid_argument);
  CHECK(map.record_traversal(1, 2, Displacement{.dx_ft = std::nan(""), .dy_ft = 0, .dtheta_rad = 0})
            .error() == Error::invalid_argument);
  CHECK(map.stats().refused_invalid == 3);
  CHECK(map.size() == 8);
}

TEST_CASE("remove_model removes the model and its place", "[model][map]") {
  FixedModelDatabase<kSmall> db;
  FixedTopologicalMap<kSmall> map;
  const std::vector<ModelPoint> pts{point(0.5, 0.5, 1.0, 0, 4)};
  REQUIRE(db.add("a", 1.0, pts, 1));
  REQUIRE(db.add("b", 1.0, pts, 2));
  REQUIRE(map.record_traversal(1, 2, std::nullopt));
  REQUIRE(remove_model(db, map, 2));
  CHECK_FALSE(db.contains(2));
  CHECK(map.size() == 0);
  CHECK(remove_model(db, map, 2).error() == Error::not_found);
}
