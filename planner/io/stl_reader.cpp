// STL intake. Binary: 80-byte header, uint32 count, 50 bytes per triangle (normal, 3 corners,
// attribute). ASCII: "solid ... facet normal ... outer loop vertex x y z ×3 endloop endfacet ...".
// A file whose size matches the binary layout is binary even if it starts with "solid" (many
// exporters write that); otherwise a file starting with "solid" is ASCII.

#include <cstring>
#include <string>

#include "planner/errors.h"
#include "planner/io/format_parsers.h"
#include "planner/io/text_scanner.h"

namespace flexcast::io {
namespace {

constexpr std::size_t kHeaderBytes = 84;
constexpr std::size_t kTriangleBytes = 50;

float read_le_float(const char* p) {
  std::uint32_t bits = static_cast<std::uint8_t>(p[0]) | static_cast<std::uint8_t>(p[1]) << 8 |
                       static_cast<std::uint8_t>(p[2]) << 16 |
                       static_cast<std::uint32_t>(static_cast<std::uint8_t>(p[3])) << 24;
  float value;
  std::memcpy(&value, &bits, sizeof value);
  return value;
}

std::uint32_t read_le_u32(const char* p) {
  return static_cast<std::uint8_t>(p[0]) | static_cast<std::uint8_t>(p[1]) << 8 |
         static_cast<std::uint8_t>(p[2]) << 16 |
         static_cast<std::uint32_t>(static_cast<std::uint8_t>(p[3])) << 24;
}

ReadMeshResult finish(std::vector<Eigen::Vector3d>& corners, std::string encoding) {
  ReadMeshResult result;
  result.format = MeshFormat::kStl;
  result.encoding = std::move(encoding);
  result.mesh = weld_triangle_soup(corners, &result.welded_vertices);
  return result;
}

ReadMeshResult parse_binary(std::string_view bytes, std::string_view source) {
  const std::uint64_t count = read_le_u32(bytes.data() + 80);
  const std::uint64_t needed = kHeaderBytes + count * kTriangleBytes;
  if (bytes.size() < needed) {
    const std::uint64_t whole = (bytes.size() - kHeaderBytes) / kTriangleBytes;
    throw InvalidMesh(std::string(source) + ": truncated binary STL: the header announces " +
                      std::to_string(count) + " triangles (" + std::to_string(needed) +
                      " bytes) but the file has " + std::to_string(bytes.size()) +
                      " bytes; triangle " + std::to_string(whole) + " is cut off at byte offset " +
                      std::to_string(kHeaderBytes + whole * kTriangleBytes));
  }
  if (bytes.size() > needed)
    throw InvalidMesh(std::string(source) + ": not a binary STL: the header announces " +
                      std::to_string(count) + " triangles (" + std::to_string(needed) +
                      " bytes) but the file has " + std::to_string(bytes.size() - needed) +
                      " more bytes, from byte offset " + std::to_string(needed));
  std::vector<Eigen::Vector3d> corners(count * 3);
  for (std::uint64_t t = 0; t < count; ++t) {
    const char* p = bytes.data() + kHeaderBytes + t * kTriangleBytes + 12;  // skip the normal
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < 3; ++k) corners[t * 3 + c][k] = read_le_float(p + 12 * c + 4 * k);
  }
  return finish(corners, "binary");
}

void expect(TextScanner& in, std::string_view word) {
  in.skip_blanks_and_newlines('\0');
  std::string_view t = in.token();
  if (t != word) in.fail("expected '" + std::string(word) + "' in ASCII STL", t);
}

ReadMeshResult parse_ascii(std::string_view bytes, std::string_view source) {
  TextScanner in(bytes, source);
  expect(in, "solid");
  in.skip_line();  // the solid's name
  std::vector<Eigen::Vector3d> corners;
  for (;;) {
    in.skip_blanks_and_newlines('\0');
    std::string_view t = in.token();
    if (t == "endsolid") break;
    if (t != "facet") in.fail("expected 'facet' or 'endsolid' in ASCII STL", t);
    expect(in, "normal");
    for (int k = 0; k < 3; ++k) in.real("normal coordinate");
    expect(in, "outer");
    expect(in, "loop");
    for (int c = 0; c < 3; ++c) {
      expect(in, "vertex");
      Eigen::Vector3d p;
      for (int k = 0; k < 3; ++k) p[k] = in.real("vertex coordinate");
      corners.push_back(p);
    }
    expect(in, "endloop");
    expect(in, "endfacet");
  }
  return finish(corners, "ascii");
}

/// True when the first bytes are printable text: a binary STL's triangle count and data are not.
bool looks_like_text(std::string_view bytes) {
  const std::string_view head = bytes.substr(0, 512);
  for (unsigned char c : head)
    if (!(c == '\n' || c == '\r' || c == '\t' || (c >= 0x20 && c < 0x7f))) return false;
  return true;
}

}  // namespace

ReadMeshResult parse_stl(std::string_view bytes, std::string_view source) {
  const bool starts_solid = bytes.substr(0, 5) == "solid";
  if (bytes.size() >= kHeaderBytes) {
    const std::uint64_t count = read_le_u32(bytes.data() + 80);
    if (bytes.size() == kHeaderBytes + count * kTriangleBytes) return parse_binary(bytes, source);
  }
  if (starts_solid) return parse_ascii(bytes, source);
  if (bytes.empty())
    throw InvalidMesh(std::string(source) + ": empty file (0 bytes), not an STL mesh");
  if (looks_like_text(bytes))
    throw InvalidMesh(std::string(source) +
                      ": neither binary nor ASCII STL: the file is text, but an ASCII STL "
                      "starts with 'solid' (is it another format renamed .stl?)");
  if (bytes.size() < kHeaderBytes)
    throw InvalidMesh(std::string(source) +
                      ": truncated binary STL: " + std::to_string(bytes.size()) +
                      " bytes, shorter than the 84-byte header; cut off at byte offset " +
                      std::to_string(bytes.size()));
  return parse_binary(bytes, source);  // reports truncation, or trailing bytes below
}

}  // namespace flexcast::io
