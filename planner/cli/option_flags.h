#pragma once
// The command line's names for the library's option fields. The planner's library names a field
// in its errors and warnings ("shell_thickness_mm must be positive", InvalidOption); flexmold
// shows the user the flag they typed ("--thickness-mm must be positive").

#include <string>
#include <string_view>

namespace flexcast::cli {

/// The flag of `field` in `command` (e.g. "moldgen", "shell_thickness_mm" -> "--thickness-mm");
/// else the flag another command has for it (advice such as "a higher max_stretch"); else `field`
/// itself. `plan` knows the fields of the stages it passes options to.
std::string flag_for_field(std::string_view command, std::string_view field);

/// `text` with every field name `command` has a flag for replaced by the flag (whole words).
std::string with_flags(std::string_view command, const std::string& text);

}  // namespace flexcast::cli
