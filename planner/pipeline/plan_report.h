#pragma once
// report.html of a plan folder, for the museum technician who decides from it whether to print
// a mold: a 3D view (viewer/), the input mesh's check, the cut layout with numbered cuts from
// five sides and a table of cuts, the stretch heat map and the optimisation's record as
// labelled SVG plots, the extraction sequence, the mold, its support, the casting recipe, and
// the one-page casting sheet (casting_sheet.html, and casting_sheet.pdf when Chromium is there).

#include <filesystem>
#include <string>

#include "planner/mesh/indexed_mesh.h"

namespace flexcast {

/// Writes DIR/report.html, its pictures and plots, DIR/viewer/ and the casting sheet from the
/// stage outputs in `dir` (each file atomically); IoError if a stage output is missing or
/// unreadable. A missing Chromium or three.js is said on the page (and stderr), not an error.
void write_plan_report(const std::filesystem::path& dir, const IndexedMesh& mesh_mm,
                       const std::string& mesh_name);

}  // namespace flexcast
