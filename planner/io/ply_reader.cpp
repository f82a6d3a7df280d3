// PLY intake (ASCII, binary_little_endian, binary_big_endian). The header declares elements and
// their properties; we keep vertex x/y/z and the face list `vertex_indices` (or `vertex_index`)
// and step over every other element and property by its declared type.

#include <cmath>
#include <cstring>
#include <string>

#include "planner/errors.h"
#include "planner/io/format_parsers.h"
#include "planner/io/text_scanner.h"
#include "planner/text_format.h"

namespace flexcast::io {
namespace {

// A file's index as it would read: whole numbers in full, anything else (huge, fractional, NaN)
// in %g.
std::string index_text(double index) {
  if (std::abs(index) < 9e15 && index == std::floor(index))
    return std::to_string(static_cast<long long>(index));
  return format_number(index, 6);
}

enum class Encoding { kAscii, kLittle, kBig };

struct Property {
  std::string name;
  int value_bytes = 0;    // size of a scalar, or of the list's items
  char value_kind = 'f';  // 'i' signed, 'u' unsigned, 'f' floating
  bool is_list = false;
  int count_bytes = 0;
  char count_kind = 'u';
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> properties;
};

bool parse_type(std::string_view t, int& bytes, char& kind) {
  struct Entry {
    const char* a;
    const char* b;
    int bytes;
    char kind;
  };
  static constexpr Entry kTypes[] = {{"char", "int8", 1, 'i'},     {"uchar", "uint8", 1, 'u'},
                                     {"short", "int16", 2, 'i'},   {"ushort", "uint16", 2, 'u'},
                                     {"int", "int32", 4, 'i'},     {"uint", "uint32", 4, 'u'},
                                     {"float", "float32", 4, 'f'}, {"double", "float64", 8, 'f'}};
  for (const Entry& e : kTypes)
    if (t == e.a || t == e.b) {
      bytes = e.bytes;
      kind = e.kind;
      return true;
    }
  return false;
}

/// Reads scalars from the body, either as ASCII tokens or as binary of either endianness.
class BodyReader {
 public:
  BodyReader(std::string_view body, std::size_t body_offset, Encoding encoding,
             std::string_view source)
      : body_(body),
        body_offset_(body_offset),
        encoding_(encoding),
        source_(source),
        text_(body, source) {}

  double read(int bytes, char kind, std::string_view what) {
    if (encoding_ == Encoding::kAscii) {
      text_.skip_blanks_and_newlines('\0');
      return text_.real(what);
    }
    if (pos_ + bytes > body_.size())
      throw InvalidMesh(std::string(source_) + ": truncated binary PLY: " + std::string(what) +
                        " cut off at byte offset " + std::to_string(body_offset_ + pos_));
    unsigned char raw[8];
    std::memcpy(raw, body_.data() + pos_, bytes);
    pos_ += bytes;
    if (encoding_ == Encoding::kBig)
      for (int i = 0; i < bytes / 2; ++i) std::swap(raw[i], raw[bytes - 1 - i]);
    switch (kind) {
      case 'f':
        if (bytes == 4) {
          float v;
          std::memcpy(&v, raw, 4);
          return v;
        } else {
          double v;
          std::memcpy(&v, raw, 8);
          return v;
        }
      case 'i': {
        std::int64_t v = 0;
        std::memcpy(&v, raw, bytes);
        const int shift = 64 - 8 * bytes;
        return static_cast<double>((v << shift) >> shift);  // sign-extend
      }
      default: {
        std::uint64_t v = 0;
        std::memcpy(&v, raw, bytes);
        return static_cast<double>(v);
      }
    }
  }
  std::size_t offset() const {
    return body_offset_ + (encoding_ == Encoding::kAscii ? text_.offset() : pos_);
  }

 private:
  std::string_view body_;
  std::size_t body_offset_;
  Encoding encoding_;
  std::string_view source_;
  TextScanner text_;
  std::size_t pos_ = 0;
};

// What the header declares, and where the body starts.
struct PlyHeader {
  Encoding encoding = Encoding::kAscii;
  std::vector<Element> elements;
  std::size_t body_offset = 0;
};

// Reads one `property` line (after the keyword) into `element`.
void parse_property(TextScanner& header, std::vector<Element>& elements) {
  if (elements.empty()) header.fail("'property' before any 'element'");
  Property p;
  std::string_view t = header.token();
  if (t == "list") {
    p.is_list = true;
    if (!parse_type(header.token(), p.count_bytes, p.count_kind))
      header.fail("unknown list count type");
    t = header.token();
  }
  if (!parse_type(t, p.value_bytes, p.value_kind)) header.fail("unknown property type", t);
  p.name = std::string(header.token());
  elements.back().properties.push_back(std::move(p));
}

PlyHeader parse_header(std::string_view bytes, std::string_view source) {
  const std::string src(source);
  const std::size_t header_end = bytes.find("end_header");
  if (bytes.substr(0, 3) != "ply" || header_end == std::string_view::npos)
    throw InvalidMesh(src +
                      ": not a PLY file (no 'ply' magic at byte offset 0 or no 'end_header')");
  TextScanner header(bytes.substr(0, header_end), source);
  header.token();  // "ply"
  PlyHeader h;
  while (!header.at_end()) {
    std::string_view keyword = header.token();
    if (keyword == "format") {
      std::string_view f = header.token();
      if (f == "ascii")
        h.encoding = Encoding::kAscii;
      else if (f == "binary_little_endian")
        h.encoding = Encoding::kLittle;
      else if (f == "binary_big_endian")
        h.encoding = Encoding::kBig;
      else
        header.fail("unknown PLY format", f);
    } else if (keyword == "element") {
      Element e;
      e.name = std::string(header.token());
      const std::int64_t count = header.integer("element count");
      if (count < 0 || count > (1ll << 32)) header.fail("element count out of range");
      e.count = static_cast<std::uint64_t>(count);
      h.elements.push_back(std::move(e));
    } else if (keyword == "property") {
      parse_property(header, h.elements);
    } else if (keyword != "comment" && keyword != "obj_info") {
      header.fail("unknown PLY header keyword", keyword);
    }
    header.skip_line();
  }
  h.body_offset = header_end + std::string_view("end_header").size();
  if (h.body_offset < bytes.size() && bytes[h.body_offset] == '\r') ++h.body_offset;
  if (h.body_offset < bytes.size() && bytes[h.body_offset] == '\n') ++h.body_offset;
  // Every scalar needs at least one byte; reject counts the file cannot hold before allocating.
  for (const Element& e : h.elements)
    if (e.count > bytes.size())
      throw InvalidMesh(src + ": header announces " + std::to_string(e.count) + " '" + e.name +
                        "' elements but the file has only " + std::to_string(bytes.size()) +
                        " bytes");
  return h;
}

// Reads the elements of the body into `mesh`: vertex positions and faces (fanned into
// triangles); every other element and property is stepped over by its declared type.
class ElementReader {
 public:
  ElementReader(BodyReader& body, IndexedMesh& mesh, std::string_view source)
      : body_(body), mesh_(mesh), src_(source) {}

  void read(const Element& e) {
    const bool is_vertex = e.name == "vertex";
    const bool is_face = e.name == "face";
    int xyz[3] = {-1, -1, -1};
    int indices_property = -1;
    for (int i = 0; i < static_cast<int>(e.properties.size()); ++i) {
      const Property& p = e.properties[i];
      if (is_vertex && !p.is_list && (p.name == "x" || p.name == "y" || p.name == "z"))
        xyz[p.name[0] - 'x'] = i;
      if (is_face && p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index"))
        indices_property = i;
    }
    if (is_vertex) {
      if (xyz[0] < 0 || xyz[1] < 0 || xyz[2] < 0)
        throw InvalidMesh(src_ + ": PLY 'vertex' element lacks an x, y or z property");
      mesh_.positions.resize(e.count);
      saw_vertices_ = true;
    }
    if (is_face && indices_property < 0)
      throw InvalidMesh(src_ + ": PLY 'face' element lacks a 'vertex_indices' list property");
    for (std::uint64_t item = 0; item < e.count; ++item) {
      for (int i = 0; i < static_cast<int>(e.properties.size()); ++i) {
        const Property& p = e.properties[i];
        if (p.is_list) {
          read_list(e, p, item, i == indices_property);
          continue;
        }
        const double v = body_.read(p.value_bytes, p.value_kind, e.name + " " + p.name);
        if (is_vertex)
          for (int k = 0; k < 3; ++k)
            if (xyz[k] == i) mesh_.positions[item][k] = v;
      }
    }
  }

 private:
  // One list property of item `item`; the face's vertex indices when `is_indices`.
  void read_list(const Element& e, const Property& p, std::uint64_t item, bool is_indices) {
    const double n = body_.read(p.count_bytes, p.count_kind, e.name + " list length");
    if (!(n >= 0 && n <= 1e6))
      throw InvalidMesh(src_ + ": " + e.name + " " + std::to_string(item) + " has a list of " +
                        index_text(n) + " items (byte offset " + std::to_string(body_.offset()) +
                        ")");
    polygon_.clear();
    for (int k = 0; k < static_cast<int>(n); ++k) {
      const double index = body_.read(p.value_bytes, p.value_kind, "face vertex index");
      if (!is_indices) continue;
      if (!saw_vertices_ || !(index >= 0 && index < static_cast<double>(mesh_.positions.size())) ||
          index != std::floor(index))
        throw InvalidMesh(src_ + ": face " + std::to_string(item) + " uses vertex index " +
                          index_text(index) + " but there are " +
                          std::to_string(mesh_.positions.size()) + " vertices (byte offset " +
                          std::to_string(body_.offset()) + ")");
      polygon_.push_back(static_cast<std::uint32_t>(index));
    }
    if (!is_indices) return;
    if (polygon_.size() < 3)
      throw InvalidMesh(src_ + ": face " + std::to_string(item) + " has " +
                        std::to_string(polygon_.size()) + " vertices; a face needs 3");
    for (std::size_t k = 1; k + 1 < polygon_.size(); ++k)
      mesh_.triangles.push_back({polygon_[0], polygon_[k], polygon_[k + 1]});
  }

  BodyReader& body_;
  IndexedMesh& mesh_;
  std::string src_;
  bool saw_vertices_ = false;
  std::vector<std::uint32_t> polygon_;
};

}  // namespace

ReadMeshResult parse_ply(std::string_view bytes, std::string_view source) {
  const PlyHeader header = parse_header(bytes, source);
  ReadMeshResult result;
  result.format = MeshFormat::kPly;
  result.encoding = header.encoding == Encoding::kAscii    ? "ascii"
                    : header.encoding == Encoding::kLittle ? "binary_little_endian"
                                                           : "binary_big_endian";
  BodyReader body(bytes.substr(header.body_offset), header.body_offset, header.encoding, source);
  ElementReader reader(body, result.mesh, source);
  for (const Element& e : header.elements) reader.read(e);
  return result;
}

}  // namespace flexcast::io
