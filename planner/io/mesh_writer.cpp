#include "planner/io/mesh_writer.h"

#include <Model/COM/NMR_DLLInterfaces.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <memory>

#include "planner/errors.h"
#include "planner/io/atomic_file.h"
#include "planner/io/mesh_reader.h"

namespace flexcast {
namespace {

void put_u32(std::ostream& out, std::uint32_t v) {
  const char b[4] = {char(v & 0xff), char(v >> 8 & 0xff), char(v >> 16 & 0xff),
                     char(v >> 24 & 0xff)};
  out.write(b, 4);
}
void put_f32(std::ostream& out, float f) {
  std::uint32_t bits;
  std::memcpy(&bits, &f, 4);
  put_u32(out, bits);
}

Eigen::Vector3d face_normal(const IndexedMesh& m, const Triangle& t) {
  const Eigen::Vector3d n =
      (m.positions[t[1]] - m.positions[t[0]]).cross(m.positions[t[2]] - m.positions[t[0]]);
  const double len = n.norm();
  return len > 0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::Zero();
}

void write_stl(const IndexedMesh& m, std::ostream& out, MeshEncoding encoding) {
  if (encoding == MeshEncoding::kAscii) {
    out << "solid flexcast\n";
    char line[160];
    for (const Triangle& t : m.triangles) {
      const Eigen::Vector3d n = face_normal(m, t);
      std::snprintf(line, sizeof line, "facet normal %.9g %.9g %.9g\n outer loop\n", n.x(), n.y(),
                    n.z());
      out << line;
      for (std::uint32_t v : t) {
        const Eigen::Vector3d& p = m.positions[v];
        std::snprintf(line, sizeof line, "  vertex %.9g %.9g %.9g\n", p.x(), p.y(), p.z());
        out << line;
      }
      out << " endloop\nendfacet\n";
    }
    out << "endsolid flexcast\n";
    return;
  }
  char header[80] = "FlexCast binary STL, millimetres";
  out.write(header, 80);
  put_u32(out, static_cast<std::uint32_t>(m.triangles.size()));
  for (const Triangle& t : m.triangles) {
    const Eigen::Vector3d n = face_normal(m, t);
    for (int k = 0; k < 3; ++k) put_f32(out, static_cast<float>(n[k]));
    for (std::uint32_t v : t)
      for (int k = 0; k < 3; ++k) put_f32(out, static_cast<float>(m.positions[v][k]));
    out.write("\0\0", 2);
  }
}

void write_obj(const IndexedMesh& m, std::ostream& out) {
  char line[128];
  for (const Eigen::Vector3d& p : m.positions) {
    std::snprintf(line, sizeof line, "v %.17g %.17g %.17g\n", p.x(), p.y(), p.z());
    out << line;
  }
  for (const Triangle& t : m.triangles)
    out << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
}

void write_off(const IndexedMesh& m, std::ostream& out) {
  out << "OFF\n" << m.positions.size() << ' ' << m.triangles.size() << " 0\n";
  char line[128];
  for (const Eigen::Vector3d& p : m.positions) {
    std::snprintf(line, sizeof line, "%.17g %.17g %.17g\n", p.x(), p.y(), p.z());
    out << line;
  }
  for (const Triangle& t : m.triangles) out << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
}

void write_ply(const IndexedMesh& m, std::ostream& out, MeshEncoding encoding) {
  const bool binary = encoding == MeshEncoding::kBinary;
  out << "ply\nformat " << (binary ? "binary_little_endian" : "ascii") << " 1.0\n"
      << "comment FlexCast, millimetres\nelement vertex " << m.positions.size()
      << "\nproperty double x\nproperty double y\nproperty double z\nelement face "
      << m.triangles.size() << "\nproperty list uchar uint vertex_indices\nend_header\n";
  if (binary) {
    for (const Eigen::Vector3d& p : m.positions)
      out.write(reinterpret_cast<const char*>(p.data()), 24);
    for (const Triangle& t : m.triangles) {
      out.put(3);
      for (std::uint32_t v : t) put_u32(out, v);
    }
    return;
  }
  char line[128];
  for (const Eigen::Vector3d& p : m.positions) {
    std::snprintf(line, sizeof line, "%.17g %.17g %.17g\n", p.x(), p.y(), p.z());
    out << line;
  }
  for (const Triangle& t : m.triangles) out << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
}

struct Release {
  void operator()(void* p) const {
    if (p) NMR::lib3mf_release(static_cast<NMR::PLib3MFBase*>(p));
  }
};

// The object's name, the model's Title and Application, and a base material the object uses.
void label_3mf(NMR::PLib3MFModel* model, NMR::PLib3MFModelMeshObject* object, const MeshPart& part,
               const std::function<void(LIB3MFRESULT, const char*)>& check) {
  check(NMR::lib3mf_object_setnameutf8(object, part.name.c_str()), "object name");
  check(NMR::lib3mf_model_addmetadatautf8(model, "Title", part.name.c_str()), "title");
  check(NMR::lib3mf_model_addmetadatautf8(model, "Application", "FlexCast flexmold"),
        "application");
  if (part.material.empty()) return;
  NMR::PLib3MFModelBaseMaterial* group_raw = nullptr;
  check(NMR::lib3mf_model_addbasematerialgroup(model, &group_raw), "material group");
  std::unique_ptr<void, Release> group(group_raw);
  DWORD index = 0, group_id = 0;
  check(NMR::lib3mf_basematerial_addmaterialutf8(group_raw, part.material.c_str(), 40, 40, 40,
                                                 &index),
        "material");
  check(NMR::lib3mf_basematerial_getresourceid(group_raw, &group_id), "material id");
  NMR::PLib3MFDefaultPropertyHandler* handler_raw = nullptr;
  check(NMR::lib3mf_object_createdefaultpropertyhandler(object, &handler_raw), "property handler");
  std::unique_ptr<void, Release> handler(handler_raw);
  check(NMR::lib3mf_defaultpropertyhandler_setbasematerial(handler_raw, group_id, index),
        "object material");
}

void write_3mf(const IndexedMesh& m, const std::filesystem::path& path, const MeshPart& part) {
  auto check = [&](LIB3MFRESULT hr, const char* what) {
    if (hr != LIB3MF_OK) throw IoError(path.string() + ": 3MF " + what + " failed");
  };
  NMR::PLib3MFModel* model_raw = nullptr;
  check(NMR::lib3mf_createmodel(&model_raw), "model creation");
  std::unique_ptr<void, Release> model(model_raw);
  check(NMR::lib3mf_model_setunit(model_raw, NMR::MODELUNIT_MILLIMETER), "unit");
  NMR::PLib3MFModelMeshObject* object_raw = nullptr;
  check(NMR::lib3mf_model_addmeshobject(model_raw, &object_raw), "mesh object");
  std::unique_ptr<void, Release> object(object_raw);
  std::vector<NMR::MODELMESHVERTEX> vertices(m.positions.size());
  for (std::size_t v = 0; v < m.positions.size(); ++v)
    for (int k = 0; k < 3; ++k) vertices[v].m_fPosition[k] = static_cast<float>(m.positions[v][k]);
  std::vector<NMR::MODELMESHTRIANGLE> triangles(m.triangles.size());
  for (std::size_t f = 0; f < m.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) triangles[f].m_nIndices[k] = m.triangles[f][k];
  check(NMR::lib3mf_meshobject_setgeometry(object_raw, vertices.data(),
                                           static_cast<DWORD>(vertices.size()), triangles.data(),
                                           static_cast<DWORD>(triangles.size())),
        "geometry");
  label_3mf(model_raw, object_raw, part, check);
  NMR::PLib3MFModelBuildItem* item_raw = nullptr;
  check(NMR::lib3mf_model_addbuilditem(model_raw, object_raw, nullptr, &item_raw), "build item");
  std::unique_ptr<void, Release> item(item_raw);
  NMR::PLib3MFModelWriter* writer_raw = nullptr;
  check(NMR::lib3mf_model_querywriter(model_raw, "3mf", &writer_raw), "writer");
  std::unique_ptr<void, Release> writer(writer_raw);
  check(NMR::lib3mf_writer_writetofileutf8(writer_raw, path.c_str()), "write");
}

}  // namespace

void write_mesh(const IndexedMesh& mesh, const std::filesystem::path& path, MeshEncoding encoding,
                const MeshPart& part) {
  const MeshFormat format = format_from_extension(path);
  if (format == MeshFormat::k3mf) {
    MeshPart named = part;
    if (named.name.empty()) named.name = path.stem().string();
    write_named_file_atomically(
        path, [&](const std::filesystem::path& temporary) { write_3mf(mesh, temporary, named); });
    return;
  }
  write_file_atomically(path, [&](std::ostream& out) {
    switch (format) {
      case MeshFormat::kStl:
        write_stl(mesh, out, encoding);
        break;
      case MeshFormat::kObj:
        write_obj(mesh, out);
        break;
      case MeshFormat::kOff:
        write_off(mesh, out);
        break;
      case MeshFormat::kPly:
        write_ply(mesh, out, encoding);
        break;
      case MeshFormat::k3mf:
        break;
    }
  });
}

}  // namespace flexcast
