#pragma once
// A scratch directory of one test in one process: mkdtemp under the system's temp folder, named
// after the running test (TMPDIR/flexcast-Suite.Test-XXXXXX), removed with everything in it when
// the object goes. Two tests, two processes or a shuffled run never share a file.

#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>
#include <string>
#include <system_error>

namespace flexcast::testing {

/// A fresh, empty directory that lives as long as this object.
class ScratchDir {
 public:
  /// Creates the directory; fails the test when it cannot.
  ScratchDir() {
    std::string name = "flexcast";
    if (const auto* info = ::testing::UnitTest::GetInstance()->current_test_info()) {
      name += std::string("-") + info->test_suite_name() + "." + info->name();
    }
    for (char& c : name) {
      if (c == '/') c = '_';  // parameterised tests are named Suite/Test/0
    }
    std::string pattern = (std::filesystem::temp_directory_path() / (name + "-XXXXXX")).string();
    if (::mkdtemp(pattern.data())) {
      path_ = pattern;
    } else {
      ADD_FAILURE() << "cannot create a scratch directory " << pattern;
    }
  }
  ~ScratchDir() {
    std::error_code ignored;
    if (!path_.empty()) std::filesystem::remove_all(path_, ignored);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  /// The directory.
  const std::filesystem::path& path() const { return path_; }
  /// A file or folder name inside it.
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

}  // namespace flexcast::testing
