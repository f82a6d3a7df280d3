#include "drivers/json_file.h"

#include <filesystem>
#include <fstream>
#include <sstream>

namespace flexcast::drivers {

JsonFileRead read_json_file(const std::string& path) {
  JsonFileRead result;
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) {
    result.error = path + " does not exist";
    return result;
  }
  if (std::filesystem::is_directory(status)) {
    result.error = path + " is a directory, not a JSON file";
    return result;
  }
  std::string text;
  try {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
      result.error = "cannot read " + path + " (permission denied?)";
      return result;
    }
    std::ostringstream buffer;
    buffer << in.rdbuf();
    if (in.bad()) throw std::ios_base::failure("read error");
    text = buffer.str();
  } catch (const std::exception&) {
    result.error = "cannot read " + path;
    return result;
  }
  try {
    result.json = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    result.error = path + " is not valid JSON (byte " + std::to_string(e.byte) + ")";
    result.json = nullptr;
  }
  return result;
}

}  // namespace flexcast::drivers
