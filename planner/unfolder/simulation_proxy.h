#pragma once
// The mold as the Unfolder simulates it: the patch layout at a uniform resolution. The seed
// remeshes every patch before simulating it (2.2.4); a scan's own triangles are far finer than a
// 2–3 mm shell can follow, and pieces simulated on them stretch in sub-millimetre features (a
// horn tip, a hoof) and are rejected, besides costing far more. The proxy is the layout decimated
// until no edge is shorter than a set length, with every patch kept a patch
// (mesh/labelled_decimation.h), so its candidate cuts correspond one to one with the full
// layout's (optionally two junctions closer than the edge length merge, and the short cut between
// them stays a cut where it separates pieces), and the optimised cuts are lifted back onto the
// full mesh:
//
//   full layout ─► decimate keeping patches ─► proxy cut graph ─► match every proxy polyline
//        ▲                                                         to a full one (same patches,
//        │                                                         same junction ends, merged)
//        └──── lift: kept cuts, piece of every face, stretch of the nearest proxy face ◄── Unfolder

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "planner/unfolder/cut_graph.h"
#include "planner/unfolder/unfolder.h"

namespace flexcast {

/// The decimated layout and its correspondence with the full one.
struct SimulationProxy {
  IndexedMesh mesh;                          ///< decimated surface, mm
  std::vector<std::int32_t> patch_of_face;   ///< patch of every proxy face (the full layout's ids)
  std::vector<std::uint32_t> source_vertex;  ///< full-mesh vertex of every proxy vertex
  CutGraph graph;                            ///< candidate cuts of the proxy
  std::vector<std::uint32_t> full_polyline;  ///< full-layout polyline of every proxy polyline
  /// Full polylines the copy merged to a point (two junctions closer than the edge length); each
  /// stays a cut exactly when its two patches end in different pieces.
  std::vector<std::uint32_t> vanished_polylines;
  std::size_t merged_junctions = 0;  ///< junction pairs merged into one point
  double closest_merged_junctions_mm =
      0;  ///< shortest distance between two merged junctions (0: none)
  std::vector<std::uint32_t>
      proxy_face_of_face;  ///< nearest proxy face in the same patch, per full face
};

/// Builds the proxy of (`mesh_mm`, `patch_of_face`, `full_graph`) with about `target_faces`
/// faces, collapsing only edges shorter than `min_edge_mm` when it is positive; with
/// `merge_junctions` two junctions joined by such an edge may merge. Returns nothing,
/// with the reason in `why_not`, if the decimated layout does not keep every patch a disk or its
/// cuts cannot be matched (simulation_resolution.h then tries a finer copy).
std::optional<SimulationProxy> make_simulation_proxy(const IndexedMesh& mesh_mm,
                                                     const std::vector<std::int32_t>& patch_of_face,
                                                     const CutGraph& full_graph,
                                                     std::size_t target_faces, std::string& why_not,
                                                     double min_edge_mm = 0,
                                                     bool merge_junctions = false);

/// The polyline of `full_graph` (on `full_mesh`) that every polyline of `other_graph` (another
/// discretisation of the same layout, on `other_mesh`) is: the one with the same two patches and
/// the same junction ends (`full_end` and `other_end` give the full-mesh junction of an end
/// vertex), several with one key going to the nearest midpoint. `taken` gets one flag per full
/// polyline, set when matched. Nothing, with the reason in `why_not`, if one has no counterpart.
std::optional<std::vector<std::uint32_t>> match_polylines(
    const IndexedMesh& full_mesh, const CutGraph& full_graph,
    const std::function<std::int64_t(std::uint32_t)>& full_end, const IndexedMesh& other_mesh,
    const CutGraph& other_graph, const std::function<std::int64_t(std::uint32_t)>& other_end,
    std::vector<bool>& taken, std::string& why_not);

/// Re-expresses an Unfolder result computed on `proxy` for the full layout: kept polylines and
/// cut lengths in the full graph, piece and stretch of every full face. History lengths stay
/// those of the proxy (the simulated geometry).
UnfoldResult lift_to_full_layout(const SimulationProxy& proxy, const CutGraph& full_graph,
                                 const UnfoldResult& proxy_result);

}  // namespace flexcast
