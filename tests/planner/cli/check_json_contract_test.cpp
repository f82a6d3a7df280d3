// The `flexmold check --json` contract of docs/planner.md, key by key, for a valid mesh and for
// each defect mesh (the finding objects: key, count, example, message), --no-self-intersections,
// a 3MF written by lib3mf itself (a build transform and a cm unit), and the exit codes of every
// flexmold command for a bad mesh and for a usage error.
#include <Model/COM/NMR_DLLInterfaces.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "planner/io/mesh_writer.h"
#include "tests/helpers/scratch_dir.h"
#include "tests/planner/helpers/test_meshes.h"
#include "tests/planner/helpers/tool_runner.h"

namespace flexcast {
namespace {

using ::testing::HasSubstr;

// Every key docs/planner.md lists for `check --json`, with the JSON type it promises.
const std::vector<std::pair<const char*, nlohmann::json::value_t>> kDocumentedKeys = {
    {"vertices", nlohmann::json::value_t::number_unsigned},
    {"faces", nlohmann::json::value_t::number_unsigned},
    {"edges", nlohmann::json::value_t::number_unsigned},
    {"components", nlohmann::json::value_t::number_unsigned},
    {"manifold", nlohmann::json::value_t::boolean},
    {"non_manifold_edges", nlohmann::json::value_t::number_unsigned},
    {"non_manifold_vertices", nlohmann::json::value_t::number_unsigned},
    {"orientable", nlohmann::json::value_t::boolean},
    {"consistently_oriented", nlohmann::json::value_t::boolean},
    {"flipped_faces", nlohmann::json::value_t::number_unsigned},
    {"outward", nlohmann::json::value_t::boolean},
    {"watertight", nlohmann::json::value_t::boolean},
    {"boundary_edges", nlohmann::json::value_t::number_unsigned},
    {"holes", nlohmann::json::value_t::number_unsigned},
    {"self_intersections", nlohmann::json::value_t::number_unsigned},
    {"degenerate_faces", nlohmann::json::value_t::number_unsigned},
    {"needle_faces", nlohmann::json::value_t::number_unsigned},
    {"volume_ml", nlohmann::json::value_t::number_float},
    {"area_cm2", nlohmann::json::value_t::number_float},
    {"bbox_mm", nlohmann::json::value_t::object},
    {"units", nlohmann::json::value_t::object},
    {"warnings", nlohmann::json::value_t::array},
    {"errors", nlohmann::json::value_t::array},
};

// Checks the documented keys and types, and every finding object; the report as parsed.
nlohmann::json checked_report(const testing::ToolRun& run, const std::string& what) {
  nlohmann::json j = nlohmann::json::parse(run.out, nullptr, false);
  EXPECT_FALSE(j.is_discarded()) << what << ": stdout is not JSON: " << run.out;
  if (j.is_discarded()) return {};
  for (const auto& [key, type] : kDocumentedKeys) {
    EXPECT_TRUE(j.contains(key)) << what << ": no " << key;
    if (!j.contains(key)) continue;
    const bool number = type == nlohmann::json::value_t::number_float;
    EXPECT_TRUE(number ? j[key].is_number() : j[key].type() == type)
        << what << ": " << key << " = " << j[key];
  }
  EXPECT_TRUE(j.contains("genus") && (j["genus"].is_number_integer() || j["genus"].is_null()))
      << what;
  for (const char* corner : {"min", "max", "size"}) {
    EXPECT_TRUE(j["bbox_mm"].contains(corner)) << what << ": bbox_mm." << corner;
    EXPECT_EQ(j["bbox_mm"][corner].size(), 3u) << what;
  }
  for (const char* list : {"warnings", "errors"}) {
    for (const nlohmann::json& f : j[list]) {
      EXPECT_TRUE(f["key"].is_string() && !f["key"].get<std::string>().empty())
          << what << ": " << f;
      EXPECT_TRUE(f["count"].is_number_unsigned() && f["count"].get<std::size_t>() > 0)
          << what << ": " << f;
      EXPECT_TRUE(f["example"].is_string() && !f["example"].get<std::string>().empty())
          << what << ": " << f;
      EXPECT_TRUE(f["message"].is_string()) << what << ": " << f;
      // The message is the one on stderr, with its count and its example.
      EXPECT_THAT(f["message"].get<std::string>(),
                  HasSubstr(std::to_string(f["count"].get<std::size_t>())))
          << what;
    }
  }
  return j;
}

// The error finding with `key` ({} when absent).
nlohmann::json finding(const nlohmann::json& report, const std::string& key) {
  for (const nlohmann::json& f : report["errors"])
    if (f["key"] == key) return f;
  return {};
}

class CheckJsonContractTest : public ::testing::Test {
 protected:
  testing::ToolRun flexmold(const std::string& args) {
    return testing::run_flexmold(args, dir_.path());
  }
  std::string write(const std::string& name, const IndexedMesh& mesh) {
    write_mesh(mesh, dir_ / name);
    return (dir_ / name).string();
  }
  testing::ScratchDir dir_;
};

TEST_F(CheckJsonContractTest, AValidMeshHasEveryDocumentedKeyAndNoFinding) {
  const testing::ToolRun run =
      flexmold("check " + write("cube.obj", testing::make_cube(10)) + " --units cm --json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json j = checked_report(run, "cube");
  EXPECT_EQ(j["vertices"], 8u);
  EXPECT_EQ(j["faces"], 12u);
  EXPECT_EQ(j["edges"], 18u);
  EXPECT_EQ(j["genus"], 0);
  EXPECT_TRUE(j["watertight"].get<bool>() && j["outward"].get<bool>() &&
              j["consistently_oriented"].get<bool>());
  EXPECT_NEAR(j["volume_ml"].get<double>(), 1000.0, 1e-6);  // a 10 cm cube
  EXPECT_NEAR(j["area_cm2"].get<double>(), 600.0, 1e-6);
  EXPECT_EQ(j["bbox_mm"]["size"], (std::vector<double>{100, 100, 100}));
  EXPECT_EQ(j["units"]["unit"], "cm");
  EXPECT_TRUE(j["errors"].empty());
}

TEST_F(CheckJsonContractTest, EachDefectIsAFindingWithItsCountAndExample) {
  struct Case {
    const char* name;
    IndexedMesh mesh;
    const char* key;
    std::size_t count;
    const char* example;
    const char* counter;  // the top-level key that counts the same defect
  };
  const std::vector<Case> cases = {
      {"holes.obj", testing::make_open_box(), "holes", 1, "edge", "holes"},
      {"fin.obj", testing::make_non_manifold_edge(), "non_manifold_edges", 1, "edge",
       "non_manifold_edges"},
      {"fan.obj", testing::make_cubes_sharing_vertex(), "non_manifold_vertices", 1, "vertex",
       "non_manifold_vertices"},
      {"flip.obj", testing::make_flipped_face(), "flipped_faces", 1, "face 0", "flipped_faces"},
      {"two.obj", testing::make_two_components(), "components", 2, "2 pieces", "components"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const testing::ToolRun run = flexmold("check " + write(c.name, c.mesh) + " --units cm --json");
    EXPECT_EQ(run.exit_code, 2) << run.err;
    const nlohmann::json j = checked_report(run, c.name);
    const nlohmann::json f = finding(j, c.key);
    ASSERT_FALSE(f.is_null()) << "no '" << c.key << "' finding in " << j["errors"];
    EXPECT_EQ(f["count"], c.count);
    EXPECT_THAT(f["example"].get<std::string>(), HasSubstr(c.example));
    EXPECT_EQ(j[c.counter], c.count);
    EXPECT_THAT(run.err, HasSubstr(f["message"].get<std::string>()));  // the same text for people
  }
}

TEST_F(CheckJsonContractTest, SelfIntersectionsAreFoundUnlessSwitchedOff) {
  const std::string mesh = write("overlap.obj", testing::make_overlapping_cubes());
  const testing::ToolRun found = flexmold("check " + mesh + " --units cm --json");
  EXPECT_EQ(found.exit_code, 2);
  const nlohmann::json j = checked_report(found, "overlap");
  const nlohmann::json f = finding(j, "self_intersections");
  ASSERT_FALSE(f.is_null()) << j["errors"];
  EXPECT_GT(j["self_intersections"].get<std::size_t>(), 0u);
  EXPECT_EQ(f["count"], j["self_intersections"]);
  EXPECT_THAT(f["example"].get<std::string>(), ::testing::MatchesRegex("faces [0-9]+ and [0-9]+"));
  // Switched off, the pairs are not looked for: no finding, a zero count. (The two overlapping
  // cubes are two components, so the mesh stays invalid for that.)
  const testing::ToolRun skipped =
      flexmold("check " + mesh + " --units cm --json --no-self-intersections");
  const nlohmann::json s = checked_report(skipped, "overlap, skipped");
  EXPECT_TRUE(finding(s, "self_intersections").is_null()) << s["errors"];
  EXPECT_EQ(s["self_intersections"], 0u);
}

// A 3MF written by lib3mf's own API (not by our writer): a 1 cm cube in a model whose unit is
// the centimetre, placed by its build item's transform (scale 3, then moved). The check sees the
// transformed part, in millimetres, and --units auto takes the file's unit.
TEST_F(CheckJsonContractTest, ALib3mfFileWithABuildTransformAndACentimetreUnit) {
  const IndexedMesh cube = testing::make_cube(1.0);
  const std::string path = (dir_ / "placed.3mf").string();
  {
    auto release = [](void* p) {
      if (p) NMR::lib3mf_release(static_cast<NMR::PLib3MFBase*>(p));
    };
    NMR::PLib3MFModel* model = nullptr;
    ASSERT_EQ(NMR::lib3mf_createmodel(&model), LIB3MF_OK);
    std::unique_ptr<void, decltype(release)> model_guard(model, release);
    ASSERT_EQ(NMR::lib3mf_model_setunit(model, NMR::MODELUNIT_CENTIMETER), LIB3MF_OK);
    NMR::PLib3MFModelMeshObject* object = nullptr;
    ASSERT_EQ(NMR::lib3mf_model_addmeshobject(model, &object), LIB3MF_OK);
    std::unique_ptr<void, decltype(release)> object_guard(object, release);
    std::vector<NMR::MODELMESHVERTEX> vertices(cube.positions.size());
    for (std::size_t v = 0; v < vertices.size(); ++v)
      for (int k = 0; k < 3; ++k)
        vertices[v].m_fPosition[k] = static_cast<float>(cube.positions[v][k]);
    std::vector<NMR::MODELMESHTRIANGLE> triangles(cube.triangles.size());
    for (std::size_t f = 0; f < triangles.size(); ++f)
      for (int k = 0; k < 3; ++k) triangles[f].m_nIndices[k] = cube.triangles[f][k];
    ASSERT_EQ(NMR::lib3mf_meshobject_setgeometry(
                  object, vertices.data(), static_cast<DWORD>(vertices.size()), triangles.data(),
                  static_cast<DWORD>(triangles.size())),
              LIB3MF_OK);
    NMR::MODELTRANSFORM transform{};  // 3 rows by 4 columns: scale 3, then (+2, +1, +5) cm
    for (int k = 0; k < 3; ++k) transform.m_fFields[k][k] = 3.0f;
    transform.m_fFields[0][3] = 2.0f;
    transform.m_fFields[1][3] = 1.0f;
    transform.m_fFields[2][3] = 5.0f;
    NMR::PLib3MFModelBuildItem* item = nullptr;
    ASSERT_EQ(NMR::lib3mf_model_addbuilditem(model, object, &transform, &item), LIB3MF_OK);
    std::unique_ptr<void, decltype(release)> item_guard(item, release);
    NMR::PLib3MFModelWriter* writer = nullptr;
    ASSERT_EQ(NMR::lib3mf_model_querywriter(model, "3mf", &writer), LIB3MF_OK);
    std::unique_ptr<void, decltype(release)> writer_guard(writer, release);
    ASSERT_EQ(NMR::lib3mf_writer_writetofileutf8(writer, path.c_str()), LIB3MF_OK);
  }
  const testing::ToolRun run = flexmold("check " + path + " --units auto --json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json j = checked_report(run, "placed.3mf");
  EXPECT_EQ(j["units"]["unit"], "cm");
  EXPECT_NEAR(j["units"]["scale_to_mm"].get<double>(), 10.0, 1e-12);
  const auto size = j["bbox_mm"]["size"].get<std::vector<double>>();
  const auto low = j["bbox_mm"]["min"].get<std::vector<double>>();
  const double placed_mm[3] = {20, 10, 50};  // the unit cube's corner (0,0,0) moved to (2,1,5) cm
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(size[k], 30.0, 1e-4) << "axis " << k;  // 3 × 1 cm
    EXPECT_NEAR(low[k], placed_mm[k], 1e-4) << "axis " << k;
  }
  EXPECT_NEAR(j["volume_ml"].get<double>(), 27.0, 1e-3);  // (3 cm)³
  EXPECT_TRUE(j["outward"].get<bool>()) << "a positive transform keeps the normals outward";
}

// Exit codes, all flexmold commands: 2 for an invalid mesh, 1 for a usage error.
TEST_F(CheckJsonContractTest, EveryCommandExitsTwoForABadMeshAndOneForAUsageError) {
  const std::string holes = write("holes.obj", testing::make_open_box());
  const std::string garbage = (dir_ / "garbage.stl").string();
  { std::ofstream(garbage) << std::string(300, 'x') << "\nnot a mesh\n"; }
  const std::string out = (dir_ / "out").string();
  struct Case {
    std::string args;
    int exit_code;
  };
  const std::vector<Case> cases = {
      {"check " + holes + " --units cm", 2},
      {"check " + garbage, 2},
      {"patchgen " + holes + " --units cm -o " + out + ".ply", 2},
      {"patchgen " + garbage + " -o " + out + ".ply", 2},
      {"plan " + holes + " --units cm -o " + out + "_job", 2},
      {"check", 1},
      {"check " + holes + " --units furlong", 1},
      {"patchgen " + holes, 1},
      {"patchgen " + holes + " -o " + out + ".ply --patches zero", 1},
      {"unfold -o " + out + ".json", 1},
      {"unfold " + out + "_missing.ply -o " + out + ".json", 1},
      {"moldgen " + out + "_missing.json " + holes + " -o " + out + ".stl", 1},
      {"moldgen", 1},
      {"supportgen " + out + "_missing.stl -o " + out + "_support.stl", 1},
      {"supportgen", 1},
      {"recipe " + out + "_missing.json -o " + out + "_recipe.json", 1},
      {"recipe", 1},
      {"plan " + holes, 1},
      {"plan " + holes + " --units cm -o " + out + "_job2 --max-stretch -1", 1},
      {"frobnicate", 1},
  };
  for (const Case& c : cases) {
    const testing::ToolRun run = flexmold(c.args);
    EXPECT_EQ(run.exit_code, c.exit_code) << "flexmold " << c.args << "\n" << run.err;
    EXPECT_FALSE(run.err.empty()) << "flexmold " << c.args << " says nothing on stderr";
  }
}

}  // namespace
}  // namespace flexcast
