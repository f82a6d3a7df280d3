#pragma once
// One table of (value, name) pairs per enum, and the two lookups every enum of the batch model
// needs: the name of a value, and the value of a name (journal rows and API documents use names).

#include <array>
#include <optional>
#include <string>
#include <utility>

namespace flexcast::cell {

/// The name of `value` in `names`, "?" when it is not there.
template <typename E, std::size_t N>
const char* name_of(const std::array<std::pair<E, const char*>, N>& names, E value) {
  for (const auto& [e, name] : names)
    if (e == value) return name;
  return "?";
}

/// The value named `text` in `names`, nullopt when none is.
template <typename E, std::size_t N>
std::optional<E> parse_name(const std::array<std::pair<E, const char*>, N>& names,
                            const std::string& text) {
  for (const auto& [e, name] : names)
    if (text == name) return e;
  return std::nullopt;
}

}  // namespace flexcast::cell
