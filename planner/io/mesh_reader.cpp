#include "planner/io/mesh_reader.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "planner/errors.h"
#include "planner/io/format_parsers.h"

namespace flexcast {

MeshFormat format_from_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (ext == ".stl") return MeshFormat::kStl;
  if (ext == ".obj") return MeshFormat::kObj;
  if (ext == ".ply") return MeshFormat::kPly;
  if (ext == ".off") return MeshFormat::kOff;
  if (ext == ".3mf") return MeshFormat::k3mf;
  throw UsageError(path.string() + ": unknown mesh format '" + ext +
                   "'; expected .stl, .obj, .ply, .off or .3mf");
}

std::string_view format_name(MeshFormat format) {
  switch (format) {
    case MeshFormat::kStl:
      return "stl";
    case MeshFormat::kObj:
      return "obj";
    case MeshFormat::kPly:
      return "ply";
    case MeshFormat::kOff:
      return "off";
    case MeshFormat::k3mf:
      return "3mf";
  }
  return "?";
}

ReadMeshResult parse_mesh(std::string_view bytes, MeshFormat format, std::string_view source) {
  ReadMeshResult result;
  switch (format) {
    case MeshFormat::kStl:
      result = io::parse_stl(bytes, source);
      break;
    case MeshFormat::kObj:
      result = io::parse_obj(bytes, source);
      break;
    case MeshFormat::kPly:
      result = io::parse_ply(bytes, source);
      break;
    case MeshFormat::kOff:
      result = io::parse_off(bytes, source);
      break;
    case MeshFormat::k3mf:
      throw UsageError(std::string(source) + ": 3MF is read from a file, not from memory");
  }
  validate_mesh_data(result.mesh, source);
  return result;
}

ReadMeshResult read_mesh(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw IoError(path.string() + ": no such file");
  if (std::filesystem::is_directory(path, ec))
    throw IoError(path.string() + ": is a directory, not a mesh file");
  const MeshFormat format = format_from_extension(path);
  if (format == MeshFormat::k3mf) {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw IoError(path.string() + ": cannot open: " + std::strerror(errno));
    if (probe.peek() == std::ifstream::traits_type::eof())
      throw InvalidMesh(path.string() + ": empty file (0 bytes), not a 3MF package");
    ReadMeshResult result = io::read_3mf(path);
    validate_mesh_data(result.mesh, path.string());
    return result;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path.string() + ": cannot open: " + std::strerror(errno));
  std::string bytes;
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  in.seekg(0, std::ios::beg);
  if (size < 0) throw IoError(path.string() + ": cannot determine the file size");
  bytes.resize(static_cast<std::size_t>(size));
  if (size > 0 && !in.read(bytes.data(), size))
    throw IoError(path.string() + ": read failed after " + std::to_string(in.gcount()) + " bytes");
  return parse_mesh(bytes, format, path.string());
}

void validate_mesh_data(const IndexedMesh& mesh, std::string_view source) {
  const std::string src(source);
  if (mesh.triangles.empty())
    throw InvalidMesh(src + ": no triangles (" + std::to_string(mesh.positions.size()) +
                      " vertices, 0 faces); is this a mesh file?");
  std::size_t bad_positions = 0, first_bad_position = 0;
  for (std::size_t v = 0; v < mesh.positions.size(); ++v)
    if (!mesh.positions[v].allFinite() && bad_positions++ == 0) first_bad_position = v;
  if (bad_positions)
    throw InvalidMesh(src + ": " + std::to_string(bad_positions) +
                      " vertices have NaN or infinite coordinates, e.g. vertex " +
                      std::to_string(first_bad_position));
  std::size_t bad_faces = 0, first_bad_face = 0;
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f)
    for (std::uint32_t v : mesh.triangles[f])
      if (v >= mesh.positions.size()) {
        if (bad_faces++ == 0) first_bad_face = f;
        break;
      }
  if (bad_faces)
    throw InvalidMesh(src + ": " + std::to_string(bad_faces) +
                      " faces use vertex indices out of range, e.g. face " +
                      std::to_string(first_bad_face) + " (there are " +
                      std::to_string(mesh.positions.size()) + " vertices)");
}

}  // namespace flexcast
