// Every mesh of the development set (../shared/meshes) that its SOURCES.md lists as valid is
// there and valid, with the genus SOURCES.md gives; every mesh there is listed; and the torus
// volume matches the analytic value. Skips visibly without ../shared.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "planner/check/mesh_check.h"
#include "planner/io/mesh_reader.h"
#include "planner/units.h"
#include "tests/planner/helpers/test_meshes.h"

namespace flexcast {
namespace {

// One valid mesh as ../shared/meshes/SOURCES.md lists it.
struct ListedMesh {
  std::string file;
  int genus = -1;
};

// The valid set of SOURCES.md: every table row before the `defective/` section, with the value
// of its "Genus" column. Throws when the file has no such table (its format changed).
std::vector<ListedMesh> listed_valid_meshes(const std::filesystem::path& sources) {
  std::ifstream in(sources);
  if (!in) throw std::runtime_error("cannot read " + sources.string());
  auto cells_of = [](const std::string& line) {
    std::vector<std::string> cells;
    std::stringstream row(line.substr(1));
    for (std::string cell; std::getline(row, cell, '|');) {
      const auto first = cell.find_first_not_of(' '), last = cell.find_last_not_of(' ');
      cells.push_back(first == std::string::npos ? "" : cell.substr(first, last - first + 1));
    }
    return cells;
  };
  std::vector<ListedMesh> listed;
  int genus_column = -1;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("`defective/`", 0) == 0) break;  // the invalid set follows
    if (line.rfind("| ", 0) != 0) continue;
    const std::vector<std::string> cells = cells_of(line);
    const auto genus = std::find(cells.begin(), cells.end(), "Genus");
    if (!cells.empty() && cells[0] == "File" && genus != cells.end()) {
      genus_column = static_cast<int>(genus - cells.begin());
      continue;
    }
    if (genus_column < 0 || cells.size() <= static_cast<std::size_t>(genus_column) ||
        cells[0].find('.') == std::string::npos)
      continue;
    listed.push_back({cells[0], std::stoi(cells[static_cast<std::size_t>(genus_column)])});
  }
  if (listed.empty())
    throw std::runtime_error(sources.string() + " lists no mesh with a Genus column");
  return listed;
}

TEST(SharedMeshes, EveryListedMeshIsPresentAndPassesTheCheckWithItsGenus) {
  const auto dir = testing::shared_meshes_dir();
  if (!dir) GTEST_SKIP() << "../shared/meshes is absent (a plain clone): nothing to check";
  const std::vector<ListedMesh> listed = listed_valid_meshes(*dir / "SOURCES.md");
  EXPECT_GE(listed.size(), 12u) << "SOURCES.md lists fewer meshes than the development set had";
  // Every mesh in the folder is listed (else its genus would go unchecked), and vice versa.
  for (const auto& file : testing::shared_meshes()) {
    const bool found = std::any_of(listed.begin(), listed.end(), [&](const ListedMesh& m) {
      return m.file == file.filename().string();
    });
    EXPECT_TRUE(found) << file.filename()
                       << " is in ../shared/meshes but not in SOURCES.md's valid set";
  }
  for (const ListedMesh& m : listed) {
    SCOPED_TRACE(m.file);
    const std::filesystem::path file = *dir / m.file;
    ASSERT_TRUE(std::filesystem::exists(file)) << "SOURCES.md lists it but the file is missing";
    ReadMeshResult read = read_mesh(file);
    convert_to_mm_in_place(read.mesh, LengthUnit::kAuto, 120.0);
    const MeshCheckResult r = run_mesh_check(read.mesh);
    EXPECT_TRUE(r.valid()) << (r.errors.empty() ? "" : r.errors.front().message);
    EXPECT_EQ(r.self_intersections, 0u);
    EXPECT_EQ(r.components, 1u);
    EXPECT_EQ(r.genus, m.genus) << "genus in SOURCES.md";
  }
}

TEST(SharedMeshes, BundledTorusHasTheAnalyticVolume) {
  // data/samples/torus.obj: ring radius 1, tube radius 0.25 (Blender torus), read as metres.
  ReadMeshResult read = read_mesh(testing::sample_path("torus.obj"));
  convert_to_mm_in_place(read.mesh, LengthUnit::kMillimetre, 0);
  const MeshCheckResult r = run_mesh_check(read.mesh);
  EXPECT_TRUE(r.valid());
  EXPECT_EQ(r.genus, 1);
  const double exact_mm3 = 2 * std::numbers::pi * std::numbers::pi * 1.0 * 0.25 * 0.25;
  // A 48 x 24 polygonal torus is inscribed in the smooth one: slightly smaller, within 2 %.
  EXPECT_LT(r.volume_ml * 1000.0, exact_mm3);
  EXPECT_NEAR(r.volume_ml * 1000.0, exact_mm3, 0.02 * exact_mm3);
}

}  // namespace
}  // namespace flexcast
