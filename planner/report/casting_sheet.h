#pragma once
// The casting sheet: one printable A4 page (print CSS) for the bench, from recipe.json and
// flexmold.json — the resin and its parts by volume and weight, the shot or cup volume, the
// pour hole and vents with their straws, the tilt program, pot life and demold times, the hand
// steps of the seed (sections 3.6–3.7) as checkboxes, and space for the batch and the operator.

#include <string>

#include <nlohmann/json_fwd.hpp>

namespace flexcast {

/// The sheet as a standalone HTML page for artefact `name`.
std::string casting_sheet_html(const std::string& name, const nlohmann::json& recipe,
                               const nlohmann::json& mold);

}  // namespace flexcast
