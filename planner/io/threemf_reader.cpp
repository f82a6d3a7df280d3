// 3MF intake through lib3mf 1.8 (Debian lib3mf-dev). Every build item is flattened: mesh objects
// directly, component objects recursively, each with its transform. The model's unit is returned
// so `--units auto` can use it.

#include <Model/COM/NMR_DLLInterfaces.h>

#include <memory>
#include <string>

#include "planner/errors.h"
#include "planner/io/format_parsers.h"

namespace flexcast::io {
namespace {

struct Release {
  void operator()(void* p) const {
    if (p) NMR::lib3mf_release(static_cast<NMR::PLib3MFBase*>(p));
  }
};
template <typename T>
using Handle = std::unique_ptr<T, Release>;

using Affine = Eigen::Matrix<double, 3, 4>;

Affine to_affine(const NMR::MODELTRANSFORM& t) {
  Affine a;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 4; ++j) a(i, j) = t.m_fFields[i][j];
  return a;
}

Affine compose(const Affine& outer, const Affine& inner) {
  Affine a;
  a.leftCols<3>() = outer.leftCols<3>() * inner.leftCols<3>();
  a.col(3) = outer.leftCols<3>() * inner.col(3) + outer.col(3);
  return a;
}

class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  void check(LIB3MFRESULT hr, void* instance, const char* what) const {
    if (hr == LIB3MF_OK) return;
    std::string detail;
    DWORD code = 0;
    LPCSTR message = nullptr;
    if (instance &&
        NMR::lib3mf_getlasterror(static_cast<NMR::PLib3MFBase*>(instance), &code, &message) ==
            LIB3MF_OK &&
        message)
      detail = std::string(": ") + message;
    throw InvalidMesh(source_ + ": 3MF " + what + " failed (lib3mf error 0x" + hex(hr) + ")" +
                      detail);
  }

  void add_object(NMR::PLib3MFModelObjectResource* object, const Affine& transform, int depth,
                  IndexedMesh& out) {
    if (depth > 32) throw InvalidMesh(source_ + ": 3MF components nest deeper than 32 levels");
    BOOL is_mesh = false, is_components = false;
    check(NMR::lib3mf_object_ismeshobject(object, &is_mesh), object, "object query");
    check(NMR::lib3mf_object_iscomponentsobject(object, &is_components), object, "object query");
    if (is_mesh) {
      DWORD vertex_count = 0, triangle_count = 0;
      check(NMR::lib3mf_meshobject_getvertexcount(object, &vertex_count), object, "vertex count");
      check(NMR::lib3mf_meshobject_gettrianglecount(object, &triangle_count), object,
            "triangle count");
      std::vector<NMR::MODELMESHVERTEX> vertices(vertex_count);
      std::vector<NMR::MODELMESHTRIANGLE> triangles(triangle_count);
      if (vertex_count)
        check(NMR::lib3mf_meshobject_getvertices(object, vertices.data(), vertex_count, nullptr),
              object, "vertices");
      if (triangle_count)
        check(NMR::lib3mf_meshobject_gettriangleindices(object, triangles.data(), triangle_count,
                                                        nullptr),
              object, "triangles");
      const auto base = static_cast<std::uint32_t>(out.positions.size());
      for (const auto& v : vertices) {
        Eigen::Vector3d p(v.m_fPosition[0], v.m_fPosition[1], v.m_fPosition[2]);
        out.positions.push_back(transform.leftCols<3>() * p + transform.col(3));
      }
      for (const auto& t : triangles) {
        Triangle tri;
        for (int k = 0; k < 3; ++k) {
          if (t.m_nIndices[k] >= vertex_count)
            throw InvalidMesh(source_ + ": 3MF triangle " + std::to_string(out.triangles.size()) +
                              " uses vertex " + std::to_string(t.m_nIndices[k]) + " of " +
                              std::to_string(vertex_count));
          tri[k] = base + t.m_nIndices[k];
        }
        out.triangles.push_back(tri);
      }
    } else if (is_components) {
      DWORD count = 0;
      check(NMR::lib3mf_componentsobject_getcomponentcount(object, &count), object,
            "component count");
      for (DWORD i = 0; i < count; ++i) {
        NMR::PLib3MFModelComponent* raw = nullptr;
        check(NMR::lib3mf_componentsobject_getcomponent(object, i, &raw), object, "component");
        Handle<void> component(raw);
        NMR::PLib3MFModelObjectResource* child_raw = nullptr;
        NMR::MODELTRANSFORM t;
        check(NMR::lib3mf_component_getobjectresource(raw, &child_raw), raw, "component object");
        Handle<void> child(child_raw);
        check(NMR::lib3mf_component_gettransform(raw, &t), raw, "component transform");
        add_object(child_raw, compose(transform, to_affine(t)), depth + 1, out);
      }
    }
  }

 private:
  static std::string hex(unsigned long v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%lx", v);
    return buf;
  }
  std::string source_;
};

std::string unit_name(DWORD unit) {
  switch (unit) {
    case NMR::MODELUNIT_MICROMETER:
      return "um";
    case NMR::MODELUNIT_MILLIMETER:
      return "mm";
    case NMR::MODELUNIT_CENTIMETER:
      return "cm";
    case NMR::MODELUNIT_INCH:
      return "in";
    case NMR::MODELUNIT_FOOT:
      return "ft";
    case NMR::MODELUNIT_METER:
      return "m";
    default:
      return "";
  }
}

}  // namespace

ReadMeshResult read_3mf(const std::filesystem::path& path) {
  Reader reader(path.string());
  NMR::PLib3MFModel* model_raw = nullptr;
  reader.check(NMR::lib3mf_createmodel(&model_raw), nullptr, "model creation");
  Handle<void> model(model_raw);
  NMR::PLib3MFModelReader* file_reader_raw = nullptr;
  reader.check(NMR::lib3mf_model_queryreader(model_raw, "3mf", &file_reader_raw), model_raw,
               "reader");
  Handle<void> file_reader(file_reader_raw);
  reader.check(NMR::lib3mf_reader_readfromfileutf8(file_reader_raw, path.c_str()), file_reader_raw,
               "read");

  ReadMeshResult result;
  result.format = MeshFormat::k3mf;
  result.encoding = "zip";
  DWORD unit = 0;
  if (NMR::lib3mf_model_getunit(model_raw, &unit) == LIB3MF_OK)
    result.declared_units = unit_name(unit);

  NMR::PLib3MFModelBuildItemIterator* items_raw = nullptr;
  reader.check(NMR::lib3mf_model_getbuilditems(model_raw, &items_raw), model_raw, "build items");
  Handle<void> items(items_raw);
  BOOL has_next = false;
  while (NMR::lib3mf_builditemiterator_movenext(items_raw, &has_next) == LIB3MF_OK && has_next) {
    NMR::PLib3MFModelBuildItem* item_raw = nullptr;
    reader.check(NMR::lib3mf_builditemiterator_getcurrent(items_raw, &item_raw), items_raw,
                 "build item");
    Handle<void> item(item_raw);
    NMR::PLib3MFModelObjectResource* object_raw = nullptr;
    reader.check(NMR::lib3mf_builditem_getobjectresource(item_raw, &object_raw), item_raw,
                 "build object");
    Handle<void> object(object_raw);
    NMR::MODELTRANSFORM t;
    reader.check(NMR::lib3mf_builditem_getobjecttransform(item_raw, &t), item_raw,
                 "build transform");
    reader.add_object(object_raw, to_affine(t), 0, result.mesh);
  }
  return result;
}

}  // namespace flexcast::io
