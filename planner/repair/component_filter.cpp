#include "planner/repair/component_filter.h"

#include <algorithm>
#include <cmath>

#include "planner/repair/face_adjacency.h"

namespace flexcast::repair {

std::vector<double> component_signed_volumes_ml(const IndexedMesh& mesh,
                                                const std::vector<std::uint32_t>& component,
                                                std::size_t count) {
  std::vector<Eigen::Vector3d> centre(count, Eigen::Vector3d::Zero());
  std::vector<double> corners(count, 0), volume6(count, 0);
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f)
    for (std::uint32_t v : mesh.triangles[f]) {
      centre[component[f]] += mesh.positions[v];
      corners[component[f]] += 1;
    }
  for (std::size_t c = 0; c < count; ++c) centre[c] /= std::max(1.0, corners[c]);
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    const Triangle& t = mesh.triangles[f];
    const Eigen::Vector3d& o = centre[component[f]];
    volume6[component[f]] +=
        (mesh.positions[t[0]] - o).dot((mesh.positions[t[1]] - o).cross(mesh.positions[t[2]] - o));
  }
  std::vector<double> volume_ml(count);
  for (std::size_t c = 0; c < count; ++c) volume_ml[c] = volume6[c] / 6.0 / 1000.0;
  return volume_ml;
}

DebrisReport drop_debris_in_place(IndexedMesh& mesh, double fraction,
                                  std::vector<std::uint8_t>* flags) {
  DebrisReport report;
  const std::vector<std::uint32_t> component = face_components(mesh, &report.components);
  if (report.components == 0) return report;
  std::vector<double> volume = component_signed_volumes_ml(mesh, component, report.components);
  for (double& v : volume) v = std::fabs(v);
  report.largest_volume_ml = *std::max_element(volume.begin(), volume.end());
  std::vector<std::uint8_t> drop_piece(report.components, 0);
  bool largest_seen = false;
  for (std::size_t c = 0; c < report.components; ++c) {
    if (volume[c] == report.largest_volume_ml && !largest_seen) {
      largest_seen = true;
      continue;
    }
    if (volume[c] < fraction * report.largest_volume_ml) {
      drop_piece[c] = 1;
      ++report.dropped;
      report.dropped_volume_ml += volume[c];
    } else {
      report.second_volume_ml = std::max(report.second_volume_ml, volume[c]);
    }
  }
  if (!report.dropped) return report;
  std::vector<std::uint8_t> keep(mesh.triangles.size());
  for (std::size_t f = 0; f < keep.size(); ++f) {
    keep[f] = !drop_piece[component[f]];
    report.dropped_faces += !keep[f];
  }
  keep_faces_in_place(mesh, keep, flags);
  return report;
}

}  // namespace flexcast::repair
