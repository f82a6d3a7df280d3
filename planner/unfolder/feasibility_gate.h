#pragma once
// Feasibility is a gate, not a warning (issue 17): a layout with a piece that does not come off
// within the stretch limit is written for the user to look at, marked `"feasible": false` with
// the offending pieces, and `flexmold unfold` exits 3 (not removable), so that neither `plan` nor
// MoldGen builds a day's print on it.

#include <string>
#include <vector>

#include "planner/io/cut_layout.h"

namespace flexcast {

/// The pieces whose stretch (one per piece, +inf: it stays on the cast) is over `max_stretch`,
/// each with a reason that says where the stretch was measured (`measured_on`, e.g. "on the
/// 2 mm verification remesh").
std::vector<InfeasiblePiece> find_infeasible_pieces(const std::vector<double>& piece_stretch,
                                                    double max_stretch,
                                                    const std::string& measured_on);

/// One line for the user: every refusal of `layout` (layout_refusals) joined with "; ".
std::string not_removable_message(const CutLayout& layout);

}  // namespace flexcast
