// Storage of place recognition (thesis Ch. 6-7) for one capacity profile (in the core arena).
#pragma once

#include <array>
#include <cstdint>

#include "marvel/core/capacity.hpp"
#include "marvel/core/recognition/alignment.hpp"
#include "marvel/core/recognition/database.hpp"

namespace marvel::core::pipeline {

/// A model's recognition features (lines, corners), kept while the model is unchanged: computing
/// them is most of a match's work, and a model changes only when it is updated.
struct PlaceFeatureCache {
  std::uint32_t id = 0;
  std::uint64_t stamp = 0;
  bool valid = false;
  recognition::SetFeatures features{};
};

template <const CapacityProfile& P>
struct PlaceWorkspace {
  std::array<PlaceFeatureCache, P.max_models> features{};
  std::array<recognition::CandidateModel, P.max_models> candidates{};
  std::array<recognition::CandidateOutcome, P.max_models> outcomes{};
  /// Per candidate slot: its extra initial alignment (the caller's seed or the identity).
  std::array<recognition::Transform2, P.max_models> seeds{};
};

}  // namespace marvel::core::pipeline
