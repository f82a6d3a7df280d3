#pragma once
// How far a repaired surface lies from the input where the input was valid: sample points of
// the result (corners, edge midpoints, centroids) are matched to their nearest face of the
// reference; samples whose nearest face was not valid (a defect, a patch) are left out.

#include <cstdint>
#include <vector>

#include "planner/mesh/indexed_mesh.h"

namespace flexcast::repair {

/// Distances of the counted samples, mm.
struct Deviation {
  double max_mm = 0;         ///< largest distance
  double p99_mm = 0;         ///< 99th percentile
  std::size_t samples = 0;   ///< samples counted (nearest reference face valid)
  std::size_t excluded = 0;  ///< samples nearest to a face that was not valid
};

/// Deviation of `result` from `reference` (both mm). Only faces of `result` whose
/// `sample_face` entry is non-zero are sampled (all when null); a sample counts when its nearest
/// reference face has a non-zero `reference_valid` entry; one farther than `cap_mm` from every
/// reference face counts as `cap_mm`.
Deviation measure_deviation(const IndexedMesh& result, const IndexedMesh& reference,
                            const std::vector<std::uint8_t>& reference_valid,
                            const std::vector<std::uint8_t>* sample_face, double cap_mm);

}  // namespace flexcast::repair
