#include "planner/repair/deviation.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>

#include "planner/repair/closest_triangle.h"

namespace flexcast::repair {

Deviation measure_deviation(const IndexedMesh& result, const IndexedMesh& reference,
                            const std::vector<std::uint8_t>& reference_valid,
                            const std::vector<std::uint8_t>* sample_face, double cap_mm) {
  const ClosestTriangleGrid grid(reference, std::max(mean_edge_length_mm(reference), cap_mm / 3));
  struct Local {
    std::vector<float> distances;
    std::size_t excluded = 0;
  };
  tbb::enumerable_thread_specific<Local> locals;
  tbb::parallel_for(std::size_t(0), result.triangles.size(), [&](std::size_t f) {
    if (sample_face && !(*sample_face)[f]) return;
    Local& local = locals.local();
    const Triangle& t = result.triangles[f];
    const Eigen::Vector3d& a = result.positions[t[0]];
    const Eigen::Vector3d& b = result.positions[t[1]];
    const Eigen::Vector3d& c = result.positions[t[2]];
    const Eigen::Vector3d samples[7] = {
        a, b, c, 0.5 * (a + b), 0.5 * (b + c), 0.5 * (c + a), (a + b + c) / 3.0};
    for (const Eigen::Vector3d& p : samples) {
      const ClosestHit hit = grid.closest(p, cap_mm);
      if (hit.face == UINT32_MAX) {
        local.distances.push_back(static_cast<float>(cap_mm));
      } else if (reference_valid[hit.face]) {
        local.distances.push_back(static_cast<float>(hit.distance_mm));
      } else {
        ++local.excluded;
      }
    }
  });
  Deviation deviation;
  std::vector<float> all;
  for (Local& local : locals) {
    all.insert(all.end(), local.distances.begin(), local.distances.end());
    deviation.excluded += local.excluded;
  }
  deviation.samples = all.size();
  if (all.empty()) return deviation;
  const std::size_t p99 =
      std::min(all.size() - 1, static_cast<std::size_t>(0.99 * static_cast<double>(all.size())));
  std::nth_element(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(p99), all.end());
  deviation.p99_mm = all[p99];
  deviation.max_mm = *std::max_element(all.begin(), all.end());
  return deviation;
}

}  // namespace flexcast::repair
