#pragma once
// A scratch job folder with a recipe.json (what MiniCell checks for), removed with the object.

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace flexcast::cell::testing {

/// A job folder named after the test process and `name`.
struct JobFolder {
  explicit JobFolder(const std::string& name = "job")
      : dir(std::filesystem::temp_directory_path() /
            ("cell_api_" + name + "_" + std::to_string(::getpid()))) {
    std::filesystem::create_directories(dir);
    std::ofstream(dir / "recipe.json") << "{}";
  }
  ~JobFolder() { std::filesystem::remove_all(dir); }
  std::filesystem::path dir;  ///< the folder
};

}  // namespace flexcast::cell::testing
