#include "planner/patchgen/patch_ply.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>

#include "planner/errors.h"

namespace flexcast {

std::array<std::uint8_t, 3> patch_colour(std::int32_t patch) {
  const double hue = std::fmod(0.13 + 0.618033988749895 * std::max(0, patch), 1.0) * 6.0;
  const double s = patch % 2 ? 0.55 : 0.75, v = patch % 3 == 1 ? 0.8 : 0.95;
  const int i = static_cast<int>(hue);
  const double f = hue - i, p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  // HSV to RGB: which of v, t, p, q each channel takes in the hue's sextant.
  const double levels[4] = {v, t, p, q};
  constexpr int kChannelLevel[6][3] = {{0, 1, 2}, {3, 0, 2}, {2, 0, 1},
                                       {2, 3, 0}, {1, 2, 0}, {0, 2, 3}};
  const int* level = kChannelLevel[i % 6];
  const double r = levels[level[0]], g = levels[level[1]], b = levels[level[2]];
  auto byte = [](double c) { return static_cast<std::uint8_t>(std::lround(255 * c)); };
  return {byte(r), byte(g), byte(b)};
}

void write_patch_ply(const IndexedMesh& mesh_mm, const std::vector<std::int32_t>& patch_of_face,
                     const std::vector<PatchBoundary>& boundaries,
                     const std::filesystem::path& path) {
  std::size_t edge_count = 0;
  for (const PatchBoundary& b : boundaries) edge_count += b.vertices.size() - 1;
  std::ostringstream out;
  out.precision(17);  // lossless: MoldGen compares these positions with the mesh it is given
  out << "ply\nformat ascii 1.0\ncomment FlexCast PatchGen patch layout, millimetres\n"
      << "element vertex " << mesh_mm.positions.size()
      << "\nproperty double x\nproperty double y\nproperty double z\n"
      << "element face " << mesh_mm.triangles.size()
      << "\nproperty list uchar int vertex_indices\nproperty int patch\n"
         "property uchar red\nproperty uchar green\nproperty uchar blue\n"
      << "element edge " << edge_count
      << "\nproperty int vertex1\nproperty int vertex2\nproperty int patch1\nproperty int "
         "patch2\nend_header\n";
  for (const Eigen::Vector3d& p : mesh_mm.positions)
    out << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
  for (std::size_t f = 0; f < mesh_mm.triangles.size(); ++f) {
    const Triangle& t = mesh_mm.triangles[f];
    const auto c = patch_colour(patch_of_face[f]);
    out << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << ' ' << patch_of_face[f] << ' ' << int(c[0])
        << ' ' << int(c[1]) << ' ' << int(c[2]) << '\n';
  }
  for (const PatchBoundary& b : boundaries)
    for (std::size_t i = 0; i + 1 < b.vertices.size(); ++i)
      out << b.vertices[i] << ' ' << b.vertices[i + 1] << ' ' << b.patches[0] << ' ' << b.patches[1]
          << '\n';
  std::filesystem::path temp = path;
  temp += ".tmp";
  {
    std::ofstream file(temp, std::ios::binary | std::ios::trunc);
    if (!file)
      throw IoError("cannot write " + temp.string() + ": " +
                    std::generic_category().message(errno));
    const std::string text = out.str();
    file.write(text.data(), static_cast<std::streamsize>(text.size()));
    if (!file.flush()) throw IoError("cannot write " + temp.string() + " (disk full?)");
  }
  std::error_code ec;
  std::filesystem::rename(temp, path, ec);
  if (ec)
    throw IoError("cannot rename " + temp.string() + " to " + path.string() + ": " + ec.message());
}

PatchPly read_patch_ply(const std::filesystem::path& path) {
  std::ifstream file(path);
  if (!file)
    throw IoError("cannot open " + path.string() + ": " + std::generic_category().message(errno));
  std::string line, word;
  std::size_t vertices = 0, faces = 0;
  bool has_patch = false;
  while (std::getline(file, line) && line != "end_header") {
    std::istringstream in(line);
    in >> word;
    if (word == "element") {
      std::string name;
      std::size_t count = 0;
      in >> name >> count;
      if (name == "vertex") vertices = count;
      if (name == "face") faces = count;
    } else if (word == "property" && line.find(" patch") != std::string::npos &&
               line.find("patch1") == std::string::npos &&
               line.find("patch2") == std::string::npos) {
      has_patch = true;
    } else if (word == "format" && line.find("ascii") == std::string::npos) {
      throw InvalidMesh(path.string() +
                        ": only the ASCII patches.ply written by PatchGen is read here");
    }
  }
  if (!has_patch)
    throw InvalidMesh(path.string() +
                      ": no per-face 'patch' property; write it with flexmold patchgen");
  PatchPly out;
  out.mesh.positions.resize(vertices);
  for (std::size_t v = 0; v < vertices; ++v) {
    Eigen::Vector3d& p = out.mesh.positions[v];
    if (!(file >> p.x() >> p.y() >> p.z()))
      throw InvalidMesh(path.string() + ": vertex " + std::to_string(v) + " is truncated");
  }
  out.mesh.triangles.resize(faces);
  out.patch_of_face.resize(faces);
  for (std::size_t f = 0; f < faces; ++f) {
    int n = 0, r = 0, g = 0, b = 0;
    Triangle& t = out.mesh.triangles[f];
    if (!(file >> n >> t[0] >> t[1] >> t[2] >> out.patch_of_face[f] >> r >> g >> b) || n != 3)
      throw InvalidMesh(path.string() + ": face " + std::to_string(f) +
                        " is truncated or not a triangle");
    for (std::uint32_t v : t)
      if (v >= vertices)
        throw InvalidMesh(path.string() + ": face " + std::to_string(f) + " uses vertex " +
                          std::to_string(v) + " out of range");
  }
  return out;
}

}  // namespace flexcast
