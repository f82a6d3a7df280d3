// libFuzzer target for the mesh readers: the first byte picks the format (STL, OBJ, OFF, PLY),
// the rest is the file. Any input must end in a mesh or an InvalidMesh, never a crash, a hang or
// an out-of-bounds access (built with -fsanitize=fuzzer,address).

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "planner/errors.h"
#include "planner/io/mesh_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  constexpr flexcast::MeshFormat kFormats[] = {
      flexcast::MeshFormat::kStl, flexcast::MeshFormat::kObj, flexcast::MeshFormat::kOff,
      flexcast::MeshFormat::kPly};
  const flexcast::MeshFormat format = kFormats[data[0] % 4];
  const std::string_view bytes(reinterpret_cast<const char*>(data + 1), size - 1);
  try {
    flexcast::parse_mesh(bytes, format, "fuzz");
  } catch (const flexcast::PlannerError&) {
  }
  return 0;
}
