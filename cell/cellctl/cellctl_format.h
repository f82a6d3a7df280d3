#pragma once
// cellctl's tables: the API's JSON documents as aligned text for people (--json prints the
// documents themselves).

#include <nlohmann/json.hpp>
#include <string>

namespace flexcast::cell {

/// "1 h 02 min 03 s" style duration of `seconds` (rounded to whole seconds).
std::string format_duration(double seconds);
/// GET /api/status as a table: state, batch id, good of target, faulty, shots, molds, finish.
std::string format_status(const nlohmann::json& status);
/// GET /api/devices as one line per device, its scalar members as key=value.
std::string format_devices(const nlohmann::json& devices);
/// GET /api/prompts as a table: id, molds, buttons, text.
std::string format_prompts(const nlohmann::json& prompts);

}  // namespace flexcast::cell
