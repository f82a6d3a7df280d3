#pragma once
// Tiny meshes built in code for the planner's tests (PMP's tests/helpers.h idea), plus access to
// the bundled samples and the optional development set in ../shared/meshes.

#include <filesystem>
#include <optional>
#include <vector>

#include "planner/mesh/indexed_mesh.h"

namespace flexcast::testing {

/// Closed axis-aligned cube [0, size]^3, 12 outward triangles.
IndexedMesh make_cube(double size = 1.0, Eigen::Vector3d origin = Eigen::Vector3d::Zero());

/// Closed torus around z: ring radius `major`, tube radius `minor`, `ring` × `tube` quads split.
IndexedMesh make_torus(double major, double minor, int ring = 48, int tube = 24);

/// Closed sphere: an icosahedron subdivided `levels` times, projected to `radius`.
IndexedMesh make_icosphere(double radius, int levels);

/// Unit cube without its top face (5 closed quads, one square hole).
IndexedMesh make_open_box();

/// Upper hemisphere cap (open, disk-like) of an icosphere, z >= 0.
IndexedMesh make_hemisphere(double radius, int levels);

/// Cube with a fin: a third triangle on one of its edges (a non-manifold edge).
IndexedMesh make_non_manifold_edge();

/// Two cubes sharing only one corner vertex (a non-manifold vertex, two fans).
IndexedMesh make_cubes_sharing_vertex();

/// Cube with triangle 0's orientation reversed.
IndexedMesh make_flipped_face();

/// Two overlapping closed cubes in one mesh (two components that intersect).
IndexedMesh make_overlapping_cubes();

/// Two disjoint closed cubes (two components, no intersection).
IndexedMesh make_two_components();

/// Concatenates meshes (indices shifted).
IndexedMesh concatenate(const std::vector<IndexedMesh>& parts);

/// Path of a file in data/samples (always present in a clone).
std::filesystem::path sample_path(const std::string& name);

/// ../shared/meshes next to the repository, if it exists (CI has it; a plain clone does not).
std::optional<std::filesystem::path> shared_meshes_dir();

/// Every mesh file in ../shared/meshes (empty when absent).
std::vector<std::filesystem::path> shared_meshes();

}  // namespace flexcast::testing
