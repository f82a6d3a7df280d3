#pragma once
// PatchGen's clean-up of a partition: split every patch that is not a topological disk, then the
// seed's simplification, merging neighbouring patches whose average normals differ by less than
// a threshold (π/16 in the seed) as long as the union stays a disk.

#include <cstdint>
#include <numbers>
#include <vector>

#include "planner/mesh/indexed_mesh.h"
#include "planner/patchgen/face_graph.h"

namespace flexcast {

/// Splits, in place, every patch of `labels` that is not a disk in two geodesic Voronoi halves
/// (seeds at the patch's farthest faces) until all are disks. Returns the number of splits.
std::size_t split_into_disks_in_place(const IndexedMesh& mesh, const FaceGraph& graph,
                                      std::vector<std::int32_t>& labels);

/// Splits patch `label` in two geodesic Voronoi halves in place; the new half gets the next free
/// label, which is returned (-1 if the patch has a single face).
std::int32_t split_patch_in_two_in_place(const FaceGraph& graph, std::vector<std::int32_t>& labels,
                                         std::int32_t label);

/// Merges, in place, neighbouring patches whose area-weighted mean normals differ by less than
/// `max_angle_rad`, smallest angle first, keeping every patch a disk. Labels are renumbered
/// 0..k-1; returns the number of merges.
std::size_t merge_similar_patches_in_place(const IndexedMesh& mesh, const FaceGraph& graph,
                                           std::vector<std::int32_t>& labels,
                                           double max_angle_rad = std::numbers::pi / 16);

/// Number of distinct labels 0..k-1 in `labels` (max + 1).
std::size_t label_count(const std::vector<std::int32_t>& labels);

}  // namespace flexcast
