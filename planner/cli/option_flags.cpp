#include "planner/cli/option_flags.h"

#include <cctype>

namespace flexcast::cli {
namespace {

struct FieldFlag {
  std::string_view command, field, flag;
};

// The options fields with a flag, by the command that takes it. `plan` passes on the fields of
// unfold and moldgen under the same flags.
constexpr FieldFlag kFieldFlags[] = {
    {"unfold", "max_stretch", "--max-stretch"},
    {"unfold", "threads", "--threads"},
    {"unfold", "max_steps", "--max-steps"},
    {"unfold", "iterations_per_step", "--pd-iterations"},
    {"unfold", "target_edge_mm", "--edge-mm"},
    {"unfold", "sim_edge_mm", "--sim-edge-mm"},
    {"unfold", "verify_edge_mm", "--verify-edge-mm"},
    {"unfold", "scale_to_mm", "--scale-to-mm"},
    {"patchgen", "size_mm", "--size-mm"},
    {"patchgen", "iterations", "--iterations"},
    {"patchgen", "merge_angle_deg", "--merge-angle-deg"},
    {"patchgen", "stretch_limit", "--stretch-limit"},
    {"patchgen", "stretch_png", "--stretch-png"},
    {"patchgen", "check_removable", "--no-removability"},
    {"moldgen", "shell_thickness_mm", "--thickness-mm"},
    {"moldgen", "voxel_mm", "--voxel-mm"},
    {"moldgen", "cut_gap_mm", "--gap-mm"},
    {"moldgen", "cut_angle_deg", "--cut-angle-deg"},
    {"moldgen", "mesh_error_mm", "--mesh-error-mm"},
    {"moldgen", "mesh_tolerance_mm", "--mesh-tolerance-mm"},
    {"moldgen", "peg_spacing_mm", "--peg-spacing-mm"},
    {"moldgen", "shaking_angle_deg", "--shaking-angle-deg"},
    {"moldgen", "directions", "--directions"},
    {"moldgen", "forced_up", "--up"},
    {"moldgen", "accept_infeasible", "--accept-infeasible"},
};

bool applies(std::string_view command, const FieldFlag& row) {
  return row.command == command ||
         (command == "plan" && (row.command == "unfold" || row.command == "moldgen"));
}

bool word_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
}

}  // namespace

std::string flag_for_field(std::string_view command, std::string_view field) {
  for (const FieldFlag& row : kFieldFlags)
    if (applies(command, row) && row.field == field) return std::string(row.flag);
  for (const FieldFlag& row : kFieldFlags)  // advice that names another command's option
    if (row.field == field) return std::string(row.flag);
  return std::string(field);
}

std::string with_flags(std::string_view command, const std::string& text) {
  std::string out;
  std::size_t i = 0;
  while (i < text.size()) {
    if (!word_char(text[i])) {
      out += text[i++];
      continue;
    }
    std::size_t end = i;
    while (end < text.size() && word_char(text[end])) ++end;
    const std::string_view word(text.data() + i, end - i);
    const bool snake = word.find('_') != std::string_view::npos;
    out += snake ? flag_for_field(command, word) : std::string(word);
    i = end;
  }
  return out;
}

}  // namespace flexcast::cli
