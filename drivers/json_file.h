#pragma once
// Reading a small JSON file (cellsim's endpoints.json) with a message for every way it can fail.

#include <nlohmann/json.hpp>
#include <string>

namespace flexcast::drivers {

/// Outcome of read_json_file().
struct JsonFileRead {
  nlohmann::json json;  ///< the document (null when `error` is set)
  std::string error;    ///< what is wrong with the file, naming it ("" on success)
};

/// Reads and parses `path`: a missing file, a folder, an unreadable file and malformed JSON (with
/// the byte offset) each get their own message. Never throws.
JsonFileRead read_json_file(const std::string& path);

}  // namespace flexcast::drivers
