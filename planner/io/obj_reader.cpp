// Wavefront OBJ intake: `v x y z [w]` and `f i[/t[/n]] ...` lines; other statements (vt, vn, g,
// o, s, usemtl, mtllib, l, p) are skipped. Polygons are fan-triangulated; negative indices count
// back from the last vertex. An index that is zero or points past the vertices read so far is
// reported with its line.

#include <string>

#include "planner/errors.h"
#include "planner/io/format_parsers.h"
#include "planner/io/text_scanner.h"

namespace flexcast::io {

ReadMeshResult parse_obj(std::string_view bytes, std::string_view source) {
  ReadMeshResult result = ascii_result(MeshFormat::kObj);
  IndexedMesh& mesh = result.mesh;
  TextScanner in(bytes, source);
  std::vector<std::uint32_t> polygon;
  while (!in.at_end()) {
    std::string_view keyword = in.token();
    if (keyword == "v") {
      Eigen::Vector3d p;
      for (int k = 0; k < 3; ++k) p[k] = in.real("vertex coordinate");
      mesh.positions.push_back(p);
    } else if (keyword == "f") {
      polygon.clear();
      while (!in.at_line_end()) {
        std::string_view corner = in.token();
        std::string_view index_text = corner.substr(0, corner.find('/'));
        std::int64_t index = 0;
        auto [end, ec] =
            std::from_chars(index_text.data(), index_text.data() + index_text.size(), index);
        if (index_text.empty() || ec != std::errc() || end != index_text.data() + index_text.size())
          in.fail("expected a vertex index in 'f' line", corner);
        const auto count = static_cast<std::int64_t>(mesh.positions.size());
        const std::int64_t resolved = index < 0 ? count + index : index - 1;
        if (index == 0 || resolved < 0 || resolved >= count)
          in.fail("face " + std::to_string(mesh.triangles.size()) + " uses vertex index " +
                      std::to_string(index) + " but only " + std::to_string(count) +
                      " vertices are defined so far",
                  corner);
        polygon.push_back(static_cast<std::uint32_t>(resolved));
      }
      if (polygon.size() < 3)
        in.fail("a face needs at least 3 vertices, this one has " + std::to_string(polygon.size()));
      for (std::size_t k = 1; k + 1 < polygon.size(); ++k)
        mesh.triangles.push_back({polygon[0], polygon[k], polygon[k + 1]});
    }
    in.skip_line();
  }
  return result;
}

}  // namespace flexcast::io
