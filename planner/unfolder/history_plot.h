#pragma once
// The Unfolder's record of cut length against maximum stretch (the seed's Figure 15), as CSV and
// as a PNG line plot.

#include <filesystem>
#include <vector>

#include "planner/unfolder/unfolder.h"

namespace flexcast {

/// Writes `step,total_cut_length_mm,max_stretch,pieces,evaluations` rows; IoError on failure.
void write_history_csv(const std::vector<UnfoldStep>& history, const std::filesystem::path& path);

/// Draws max stretch (y) against total cut length (x, decreasing to the right as cuts are
/// removed), with the feasibility limit as a red line, and writes a PNG; IoError on failure.
void write_history_plot(const std::vector<UnfoldStep>& history, double max_stretch_limit,
                        const std::filesystem::path& path);

}  // namespace flexcast
