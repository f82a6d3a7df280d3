// Mesh intake: every format reads back what was written, STL soups are welded, and every kind of
// bad input is rejected with a message naming what is wrong and where.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include "planner/errors.h"
#include "planner/io/mesh_reader.h"
#include "planner/io/mesh_writer.h"
#include "tests/planner/helpers/test_meshes.h"

namespace flexcast {
namespace {

using ::testing::HasSubstr;

class MeshReaderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("flexcast_reader_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path write_bytes(const std::string& name, const std::string& bytes) {
    const auto path = dir_ / name;
    std::ofstream(path, std::ios::binary) << bytes;
    return path;
  }
  std::string invalid_message(const std::filesystem::path& path) {
    try {
      read_mesh(path);
    } catch (const InvalidMesh& e) {
      return e.what();
    }
    ADD_FAILURE() << "expected InvalidMesh for " << path;
    return {};
  }
  std::filesystem::path dir_;
};

void expect_same_mesh(const IndexedMesh& a, const IndexedMesh& b, double tolerance) {
  ASSERT_EQ(a.positions.size(), b.positions.size());
  ASSERT_EQ(a.triangles.size(), b.triangles.size());
  for (std::size_t v = 0; v < a.positions.size(); ++v)
    EXPECT_LE((a.positions[v] - b.positions[v]).norm(), tolerance) << "vertex " << v;
  for (std::size_t f = 0; f < a.triangles.size(); ++f)
    EXPECT_EQ(a.triangles[f], b.triangles[f]) << "face " << f;
}

TEST_F(MeshReaderTest, EveryFormatRoundTrips) {
  const IndexedMesh torus = testing::make_torus(30, 10, 12, 8);
  for (const char* name : {"t.obj", "t.off", "t.ply", "t.3mf"}) {
    for (MeshEncoding encoding : {MeshEncoding::kBinary, MeshEncoding::kAscii}) {
      write_mesh(torus, dir_ / name, encoding);
      const ReadMeshResult read = read_mesh(dir_ / name);
      SCOPED_TRACE(name);
      expect_same_mesh(torus, read.mesh, std::string(name) == "t.3mf" ? 1e-5 : 1e-12);
    }
  }
}

TEST_F(MeshReaderTest, StlSoupsAreWeldedIntoAnIndexedMesh) {
  const IndexedMesh torus = testing::make_torus(30, 10, 12, 8);
  for (MeshEncoding encoding : {MeshEncoding::kBinary, MeshEncoding::kAscii}) {
    write_mesh(torus, dir_ / "t.stl", encoding);
    const ReadMeshResult read = read_mesh(dir_ / "t.stl");
    EXPECT_EQ(read.encoding, encoding == MeshEncoding::kBinary ? "binary" : "ascii");
    EXPECT_EQ(read.mesh.positions.size(), torus.positions.size());
    EXPECT_EQ(read.mesh.triangles.size(), torus.triangles.size());
    EXPECT_EQ(read.welded_vertices, 3 * torus.triangles.size() - torus.positions.size());
  }
}

TEST_F(MeshReaderTest, BinaryStlStartingWithSolidIsStillBinary) {
  const IndexedMesh cube = testing::make_cube(10);
  write_mesh(cube, dir_ / "c.stl");
  std::string bytes;
  {
    std::ifstream in(dir_ / "c.stl", std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  bytes.replace(0, 5, "solid");
  const ReadMeshResult read = parse_mesh(bytes, MeshFormat::kStl, "c.stl");
  EXPECT_EQ(read.encoding, "binary");
  EXPECT_EQ(read.mesh.triangles.size(), 12u);
}

TEST_F(MeshReaderTest, ObjPolygonsSlashesAndNegativeIndices) {
  const auto path = write_bytes("q.obj",
                                "# a quad and a triangle\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                "vn 0 0 1\nvt 0 0\nf 1/1/1 2/1/1 3//1 4\nv 0 0 1\nf -1 -5 -4\n");
  const ReadMeshResult read = read_mesh(path);
  ASSERT_EQ(read.mesh.triangles.size(), 3u);
  EXPECT_EQ(read.mesh.triangles[0], (Triangle{0, 1, 2}));
  EXPECT_EQ(read.mesh.triangles[1], (Triangle{0, 2, 3}));
  EXPECT_EQ(read.mesh.triangles[2], (Triangle{4, 0, 1}));
}

TEST_F(MeshReaderTest, OffWithColoursAndComments) {
  const auto path = write_bytes("c.off",
                                "COFF\n# comment\n3 1 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n"
                                "0 1 0 0 0 255 255\n3 0 1 2 10 20 30\n");
  const ReadMeshResult read = read_mesh(path);
  ASSERT_EQ(read.mesh.triangles.size(), 1u);
  EXPECT_DOUBLE_EQ(read.mesh.positions[1].x(), 1.0);
}

TEST_F(MeshReaderTest, BigEndianPlyWithExtraProperties) {
  std::string bytes =
      "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nproperty uchar red\nelement face 1\nproperty uchar flags\n"
      "property list uchar int vertex_indices\nend_header\n";
  auto put_be = [&](const void* p, int n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (int i = n - 1; i >= 0; --i) bytes.push_back(static_cast<char>(b[i]));
  };
  const float xyz[3][3] = {{0, 0, 0}, {2, 0, 0}, {0, 3, 0}};
  for (const auto& p : xyz) {
    for (float c : p) put_be(&c, 4);
    bytes.push_back(static_cast<char>(200));
  }
  bytes.push_back(7);
  bytes.push_back(3);
  for (std::int32_t i : {0, 1, 2}) put_be(&i, 4);
  const ReadMeshResult read = read_mesh(write_bytes("b.ply", bytes));
  EXPECT_EQ(read.encoding, "binary_big_endian");
  ASSERT_EQ(read.mesh.triangles.size(), 1u);
  EXPECT_FLOAT_EQ(read.mesh.positions[2].y(), 3.0f);
}

TEST_F(MeshReaderTest, MissingFileIsAnIoError) {
  EXPECT_THROW(read_mesh(dir_ / "absent.obj"), IoError);
  EXPECT_THAT([&] { read_mesh(dir_); },
              ::testing::ThrowsMessage<IoError>(HasSubstr("is a directory")));
  EXPECT_THROW(read_mesh(write_bytes("mesh.xyz", "1 2 3\n")), UsageError);  // unknown extension
}

TEST_F(MeshReaderTest, EmptyFilesAreRejectedInEveryFormat) {
  for (const char* name : {"e.stl", "e.obj", "e.off", "e.ply", "e.3mf"}) {
    const std::string message = invalid_message(write_bytes(name, ""));
    EXPECT_THAT(message, HasSubstr(name));
  }
}

TEST_F(MeshReaderTest, RandomBytesNeverCrash) {
  std::mt19937 rng(42);
  for (int trial = 0; trial < 50; ++trial) {
    std::string bytes(1 + rng() % 4000, '\0');
    for (char& c : bytes) c = static_cast<char>(rng());
    for (const char* name : {"r.stl", "r.obj", "r.off", "r.ply", "r.3mf"}) {
      const auto path = write_bytes(name, bytes);
      EXPECT_THROW(read_mesh(path), InvalidMesh) << name << " trial " << trial;
    }
  }
}

TEST_F(MeshReaderTest, TruncatedBinaryStlNamesTheByteOffset) {
  write_mesh(testing::make_cube(10), dir_ / "c.stl");
  std::string bytes;
  {
    std::ifstream in(dir_ / "c.stl", std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  bytes.resize(84 + 50 * 5 + 20);  // cut inside triangle 5
  const std::string message = invalid_message(write_bytes("t.stl", bytes));
  EXPECT_THAT(message, HasSubstr("truncated binary STL"));
  EXPECT_THAT(message, HasSubstr("12 triangles"));
  EXPECT_THAT(message, HasSubstr("triangle 5"));
  EXPECT_THAT(message, HasSubstr("byte offset 334"));
  EXPECT_THAT(invalid_message(write_bytes("h.stl", std::string(40, '\x01'))),
              HasSubstr("84-byte header"));
  EXPECT_THAT(invalid_message(write_bytes("x.stl", std::string(40, 'x'))),
              HasSubstr("neither binary nor ASCII STL"));
}

TEST_F(MeshReaderTest, FaceIndexOutOfRangeNamesTheFace) {
  EXPECT_THAT(
      invalid_message(write_bytes("i.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n")),
      HasSubstr("i.obj:5: face 1 uses vertex index 9"));
  EXPECT_THAT(invalid_message(write_bytes("i.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n")),
              HasSubstr("face 0 uses vertex index 3"));
  EXPECT_THAT(
      invalid_message(write_bytes("i.ply",
                                  "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                  "property float y\nproperty float z\nelement face 1\n"
                                  "property list uchar int vertex_indices\nend_header\n"
                                  "0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n")),
      HasSubstr("face 0 uses vertex index 7"));
  // An index too large for any integer (found by the fuzzer) is reported as written, not converted.
  EXPECT_THAT(
      invalid_message(write_bytes("h.ply",
                                  "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                  "property float y\nproperty float z\nelement face 1\n"
                                  "property list uchar int vertex_indices\nend_header\n"
                                  "0 0 0\n1 0 0\n0 1 0\n3 0 4444444444444444444444\n")),
      HasSubstr("face 0 uses vertex index 4.44444e+21"));
  for (const char* index : {"nan", "1.5"})
    EXPECT_THAT(invalid_message(write_bytes(
                    "x.ply", std::string("ply\nformat ascii 1.0\nelement vertex 3\n"
                                         "property float x\nproperty float y\nproperty float z\n"
                                         "element face 1\nproperty list uchar int vertex_indices\n"
                                         "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 ") +
                                 index + "\n")),
                HasSubstr("face 0 uses vertex index " + std::string(index)));
}

TEST_F(MeshReaderTest, NanAndInfiniteCoordinatesNameTheVertex) {
  const std::string message =
      invalid_message(write_bytes("n.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv nan 0 inf\nf 1 2 3\n"));
  EXPECT_THAT(message, HasSubstr("1 vertices have NaN or infinite coordinates, e.g. vertex 3"));
  IndexedMesh cube = testing::make_cube();
  cube.positions[5].y() = std::numeric_limits<double>::infinity();
  write_mesh(cube, dir_ / "inf.stl");
  EXPECT_THAT(invalid_message(dir_ / "inf.stl"), HasSubstr("NaN or infinite"));
}

TEST_F(MeshReaderTest, SyntaxErrorsNameTheLine) {
  EXPECT_THAT(invalid_message(write_bytes("s.obj", "v 0 0 0\nv 1 x 0\n")),
              HasSubstr("s.obj:2: expected vertex coordinate"));
  EXPECT_THAT(invalid_message(write_bytes(
                  "s.stl", "solid x\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 0\n")),
              HasSubstr("s.stl:5: expected 'vertex'"));
  EXPECT_THAT(invalid_message(write_bytes("s.off", "OFF\n100 1 0\n0 0 0\n")),
              HasSubstr("header announces 100 vertices"));
}

}  // namespace
}  // namespace flexcast
