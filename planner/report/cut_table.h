#pragma once
// The table of cuts a technician works from: every cut of the layout with its length, the pegs
// MoldGen put along it and the mold pieces on its two sides (the same piece twice for a slit
// that opens one piece).

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "planner/mesh/indexed_mesh.h"

namespace flexcast {

/// One row of the table.
struct CutRow {
  std::uint32_t number = 0;          ///< the cut's number on the pictures (its id + 1)
  double length_mm = 0;              ///< polyline length on the artefact
  int pegs = -1;                     ///< pegs along it (-1: flexmold.json does not say per cut)
  std::vector<std::int32_t> pieces;  ///< mold pieces along its two sides, distinct, ascending
  std::array<std::int32_t, 2> patches{-1, -1};  ///< the initial patches it separates
};

/// The rows of `layout` (cut_layout.json) on `mesh_mm` (the mesh it was made for), with the
/// pegs per cut from `mold` (flexmold.json `cuts[].pegs`, when present).
std::vector<CutRow> cut_rows(const IndexedMesh& mesh_mm, const nlohmann::json& layout,
                             const nlohmann::json& mold);

/// The rows as an HTML table (with a total line).
std::string cut_table_html(const std::vector<CutRow>& rows, std::size_t total_pegs);

}  // namespace flexcast
