#include "planner/unfolder/feasibility_gate.h"

#include <cmath>

#include "planner/text_format.h"

namespace flexcast {

std::vector<InfeasiblePiece> find_infeasible_pieces(const std::vector<double>& piece_stretch,
                                                    double max_stretch,
                                                    const std::string& measured_on) {
  std::vector<InfeasiblePiece> out;
  for (std::size_t p = 0; p < piece_stretch.size(); ++p) {
    const double s = piece_stretch[p];
    if (s <= max_stretch) continue;
    out.push_back({p, s,
                   (std::isfinite(s) ? "stretches to " + format_number(s, 6)
                                     : std::string("does not come off the cast")) +
                       " " + measured_on});
  }
  return out;
}

std::string not_removable_message(const CutLayout& layout) {
  std::string text;
  for (const std::string& why : layout_refusals(layout)) text += (text.empty() ? "" : "; ") + why;
  return text;
}

}  // namespace flexcast
