#include "planner/patchgen/patchgen.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "planner/errors.h"
#include "planner/io/cut_layout.h"
#include "planner/io/mesh_reader.h"
#include "planner/patchgen/face_graph.h"
#include "planner/patchgen/patch_ply.h"
#include "planner/patchgen/patchgen_command.h"
#include "planner/units.h"
#include "tests/helpers/scratch_dir.h"
#include "tests/planner/helpers/test_meshes.h"

namespace flexcast {
namespace {

// What PatchGen promises: every face in exactly one patch, every patch a disk, boundaries
// between two different patches along edges they share.
void expect_valid_layout(const IndexedMesh& mesh, const PatchGenResult& r) {
  ASSERT_EQ(r.patch_of_face.size(), mesh.triangles.size());
  const FaceGraph g = build_face_graph(mesh);
  std::vector<std::size_t> size(r.patches, 0);
  for (std::int32_t p : r.patch_of_face) {
    ASSERT_GE(p, 0);
    ASSERT_LT(static_cast<std::size_t>(p), r.patches);
    ++size[p];
  }
  for (std::size_t p = 0; p < r.patches; ++p) {
    EXPECT_GT(size[p], 0u) << "patch " << p;
    EXPECT_TRUE(is_topological_disk(mesh, g, r.patch_of_face, static_cast<std::int32_t>(p)))
        << "patch " << p;
  }
  for (const PatchBoundary& b : r.boundaries) {
    EXPECT_NE(b.patches[0], b.patches[1]);
    EXPECT_GE(b.vertices.size(), 2u);
    EXPECT_GT(b.length_mm, 0);
  }
}

IndexedMesh load_mm(const std::filesystem::path& path, double size_mm = 150) {
  ReadMeshResult read = read_mesh(path);
  convert_to_mm_in_place(read.mesh, LengthUnit::kAuto, size_mm);
  return read.mesh;
}

TEST(LayoutPatchGen, BothLayoutsGiveDiskPatchesCoveringTheTorus) {
  const IndexedMesh torus = load_mm(testing::sample_path("torus.obj"));
  for (PatchLayoutMethod method : {PatchLayoutMethod::kVsa, PatchLayoutMethod::kVoronoi}) {
    PatchGenOptions o;
    o.method = method;
    o.patches = 24;
    o.check_removable = false;
    const PatchGenResult r = run_patchgen(torus, o);
    expect_valid_layout(torus, r);
    EXPECT_GE(r.patches, 8u);
  }
}

TEST(LayoutPatchGen, EveryPatchOfTheSampleComesOffOnItsOwn) {
  const IndexedMesh torus = load_mm(testing::sample_path("torus.obj"));
  const PatchGenResult r = run_patchgen(torus);
  expect_valid_layout(torus, r);
  ASSERT_EQ(r.removability.size(), r.patches);
  EXPECT_EQ(r.not_removable, 0u);
  EXPECT_LE(r.worst_stretch, PatchGenOptions{}.stretch_limit);
  for (const PatchRemovability& p : r.removability)
    EXPECT_EQ(p.status, ExtractionStatus::kExtracted);
}

TEST(LayoutPatchGen, SharedMeshesGiveDiskPatchesThatComeOff) {
  if (!testing::shared_meshes_dir()) GTEST_SKIP() << "../shared/meshes is absent (plain clone)";
  // A few small meshes keep this fast; bench/planner/patchgen runs all of them.
  for (const char* name : {"gargo.off", "decimated-knight.off"}) {
    const std::filesystem::path path = *testing::shared_meshes_dir() / name;
    const IndexedMesh mesh = load_mm(path);
    const PatchGenResult r = run_patchgen(mesh);
    SCOPED_TRACE(std::string(name) + ": " + std::to_string(r.patches) + " patches, worst stretch " +
                 std::to_string(r.worst_stretch));
    expect_valid_layout(mesh, r);
    ASSERT_EQ(r.removability.size(), r.patches);
    std::size_t extracted = 0;
    for (const PatchRemovability& p : r.removability)
      extracted += p.status == ExtractionStatus::kExtracted;
    // Almost every patch comes off with low stretch; the few that do not are reported (worst
    // patch and count) rather than hidden. bench/planner/patchgen runs every shared mesh.
    EXPECT_GE(extracted * 10, r.patches * 9);
    EXPECT_LE(r.not_removable * 6, r.patches);
  }
}

TEST(LayoutPatchGen, RejectsOpenMeshes) {
  EXPECT_THROW(run_patchgen(testing::make_open_box()), InvalidMesh);
  EXPECT_THROW(run_patchgen(testing::make_non_manifold_edge()), InvalidMesh);
}

TEST(LayoutPatchPly, RoundTripsPatchIdsAndWritesTheCutLayoutContract) {
  const IndexedMesh torus = load_mm(testing::sample_path("torus.obj"));
  PatchGenOptions o;
  o.patches = 20;
  o.check_removable = false;
  const PatchGenResult r = run_patchgen(torus, o);
  const testing::ScratchDir scratch;
  const std::filesystem::path& dir = scratch.path();
  write_patch_ply(torus, r.patch_of_face, r.boundaries, dir / "patches.ply");
  const PatchPly back = read_patch_ply(dir / "patches.ply");
  EXPECT_EQ(back.patch_of_face, r.patch_of_face);
  ASSERT_EQ(back.mesh.positions.size(), torus.positions.size());
  // Lossless: MoldGen compares these positions with the mesh it is given (issue 21).
  EXPECT_EQ(back.mesh.positions, torus.positions);

  const CutLayout layout = patch_cut_layout(torus, r, o);
  write_cut_layout(layout, dir / "cut_layout.json");
  const CutLayout read = read_cut_layout(dir / "cut_layout.json");
  EXPECT_TRUE(same_mesh(read.mesh, mesh_fingerprint(torus)));
  EXPECT_EQ(read.cuts.size(), r.boundaries.size());
  EXPECT_EQ(read.pieces, r.patches);
  double total = 0;
  for (const Cut& c : read.cuts) total += c.length_mm;
  EXPECT_NEAR(total, read.total_cut_length_mm, 1e-6);
}

TEST(LayoutPatchgenCommand, WritesPlyAndCutsAndRejectsBadOptions) {
  const testing::ScratchDir scratch;
  const std::filesystem::path& dir = scratch.path();
  const std::string mesh = testing::sample_path("torus.obj").string();
  const std::string ply = (dir / "p.ply").string(), cuts = (dir / "c.json").string();
  std::vector<std::string> args = {"flexmold", "patchgen",          mesh,      "-o",
                                   ply,        "--units",           "auto",    "--size-mm",
                                   "120",      "--layout",          "voronoi", "--patches",
                                   "20",       "--no-removability", "--cuts",  cuts};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  EXPECT_EQ(cli::run_patchgen_command(static_cast<int>(argv.size()), argv.data(), 2), 0);
  EXPECT_TRUE(std::filesystem::exists(ply));
  EXPECT_GT(read_cut_layout(cuts).cuts.size(), 10u);
  args[10] = "hexagons";
  argv.clear();
  for (std::string& a : args) argv.push_back(a.data());
  EXPECT_THROW(cli::run_patchgen_command(static_cast<int>(argv.size()), argv.data(), 2),
               UsageError);
}

}  // namespace
}  // namespace flexcast
