// The 3MF a print service or PrusaSlicer gets (issue 18): millimetres, the part's name and its
// material in the model, and a file PrusaSlicer reads as one closed part.

#include "planner/io/mesh_writer.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <regex>
#include <string>

#include "tests/helpers/scratch_dir.h"
#include "tests/planner/helpers/test_meshes.h"

namespace flexcast {
namespace {

using ::testing::ContainsRegex;
using ::testing::HasSubstr;
using ::testing::Not;

// Standard output of a shell command (stderr joined), or "" when it cannot run.
std::string output_of(const std::string& command) {
  std::string out;
  if (FILE* pipe = ::popen((command + " 2>&1").c_str(), "r")) {
    char buffer[4096];
    for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;)
      out.append(buffer, n);
    ::pclose(pipe);
  }
  return out;
}

bool have(const char* program) {
  return std::system((std::string("command -v ") + program + " >/dev/null 2>&1").c_str()) == 0;
}

TEST(MeshWriter3mf, CarriesTheUnitThePartNameAndTheMaterial) {
  if (!have("unzip")) GTEST_SKIP() << "unzip is not installed: the 3MF's model XML cannot be read";
  const testing::ScratchDir dir;
  const auto path = dir.path() / "mold.3mf";
  write_mesh(testing::make_icosphere(20, 1), path, MeshEncoding::kBinary,
             {"FlexMold ball", "TPU 92A"});
  const std::string model = output_of("unzip -p '" + path.string() + "' 3D/3dmodel.model");
  EXPECT_THAT(model, HasSubstr("unit=\"millimeter\""));
  EXPECT_THAT(model, HasSubstr("<metadata name=\"Title\">FlexMold ball</metadata>"));
  EXPECT_THAT(model, ContainsRegex("<base name=\"TPU 92A\""));
  // The object names the part and uses the material (pid = the material group, pindex 0).
  const std::regex uses_material(
      R"re(<basematerials id="([0-9]+)">[\s\S]*<object id="[0-9]+" name="FlexMold ball" [^>]*pid="\1" pindex="0")re");
  EXPECT_TRUE(std::regex_search(model, uses_material)) << model.substr(0, 1200);
}

TEST(MeshWriter3mf, NamesThePartAfterTheFileAndNoMaterialByDefault) {
  if (!have("unzip")) GTEST_SKIP() << "unzip is not installed: the 3MF's model XML cannot be read";
  const testing::ScratchDir dir;
  const auto path = dir.path() / "support.3mf";
  write_mesh(testing::make_cube(10.0), path);
  const std::string model = output_of("unzip -p '" + path.string() + "' 3D/3dmodel.model");
  EXPECT_THAT(model, HasSubstr("unit=\"millimeter\""));
  EXPECT_THAT(model, HasSubstr("name=\"support\""));
  EXPECT_THAT(model, Not(HasSubstr("basematerials")));
}

TEST(MeshWriter3mf, OpensInPrusaSlicerAsOneClosedPart) {
  if (!have("prusa-slicer"))
    GTEST_SKIP() << "prusa-slicer is not installed: cannot check that it reads the 3MF";
  const testing::ScratchDir dir;
  const auto path = dir.path() / "mold.3mf";
  const IndexedMesh ball = testing::make_icosphere(20, 2);
  write_mesh(ball, path, MeshEncoding::kBinary, {"FlexMold ball", "TPU 92A"});
  const std::string info = output_of("prusa-slicer --info '" + path.string() + "'");
  EXPECT_THAT(info, HasSubstr("number_of_facets = " + std::to_string(ball.triangles.size())))
      << info;
  EXPECT_THAT(info, HasSubstr("manifold = yes")) << info;
  EXPECT_THAT(info, ContainsRegex("size_x = 39\\.[0-9]+|size_x = 40\\.0"))
      << info;  // millimetres, not metres
}

}  // namespace
}  // namespace flexcast
