#pragma once
// The closing lines of `flexmold plan`: what the job folder now holds and what it will cost to
// make, so a 40 KB scan that became a folder of 100 MB does not do so without a word.

#include <filesystem>
#include <string>

namespace flexcast {

/// Lines for the console: each stage output with its size, the mold's triangles, the support's
/// print time as the slicer estimated it, and the folder's total size.
std::string plan_summary(const std::filesystem::path& dir);

}  // namespace flexcast
