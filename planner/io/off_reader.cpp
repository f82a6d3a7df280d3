// OFF intake: an optional "OFF"/"COFF"/"NOFF"/"CNOFF" header line, then "V F E" counts, V lines
// of coordinates (extra columns such as colours ignored), F lines "n i0 ... i(n-1) [colour]".

#include <string>

#include "planner/errors.h"
#include "planner/io/format_parsers.h"
#include "planner/io/text_scanner.h"

namespace flexcast::io {

ReadMeshResult parse_off(std::string_view bytes, std::string_view source) {
  ReadMeshResult result = ascii_result(MeshFormat::kOff);
  IndexedMesh& mesh = result.mesh;
  TextScanner in(bytes, source);
  if (in.at_end()) throw InvalidMesh(std::string(source) + ": empty file, not an OFF mesh");
  {
    TextScanner peek = in;
    std::string_view first = peek.token();
    if (first.size() >= 3 && first.substr(first.size() - 3) == "OFF") {
      if (first != "OFF" && first != "COFF" && first != "NOFF" && first != "CNOFF")
        in.fail("unsupported OFF variant", first);
      in.token();
      in.skip_blanks_and_newlines();
    }
  }
  const std::int64_t vertex_count = in.integer("vertex count");
  const std::int64_t face_count = in.integer("face count");
  if (!in.at_line_end()) in.integer("edge count");
  constexpr std::int64_t kMaxCount = 1ll << 31;
  if (vertex_count < 0 || face_count < 0 || vertex_count >= kMaxCount || face_count >= kMaxCount)
    in.fail("vertex or face count out of range");
  // Each vertex needs at least 6 bytes of text; reject impossible counts before allocating.
  if (static_cast<std::uint64_t>(vertex_count) > bytes.size())
    in.fail("header announces " + std::to_string(vertex_count) +
            " vertices but the file has only " + std::to_string(bytes.size()) + " bytes");
  mesh.positions.resize(static_cast<std::size_t>(vertex_count));
  for (Eigen::Vector3d& p : mesh.positions) {
    in.skip_blanks_and_newlines();
    for (int k = 0; k < 3; ++k) p[k] = in.real("vertex coordinate");
    in.skip_line();
  }
  std::vector<std::uint32_t> polygon;
  for (std::int64_t f = 0; f < face_count; ++f) {
    in.skip_blanks_and_newlines();
    const std::int64_t n = in.integer("face vertex count");
    if (n < 3 || n > 1000000)
      in.fail("face " + std::to_string(f) + " has " + std::to_string(n) + " vertices");
    polygon.clear();
    for (std::int64_t k = 0; k < n; ++k) {
      const std::int64_t index = in.integer("vertex index");
      if (index < 0 || index >= vertex_count)
        in.fail("face " + std::to_string(f) + " uses vertex index " + std::to_string(index) +
                " but there are " + std::to_string(vertex_count) + " vertices");
      polygon.push_back(static_cast<std::uint32_t>(index));
    }
    for (std::size_t k = 1; k + 1 < polygon.size(); ++k)
      mesh.triangles.push_back({polygon[0], polygon[k], polygon[k + 1]});
    in.skip_line();
  }
  return result;
}

}  // namespace flexcast::io
