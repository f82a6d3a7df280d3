#include "planner/pipeline/plan_stages.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "planner/errors.h"
#include "planner/io/atomic_file.h"

namespace flexcast {
namespace {

void mix(std::uint64_t& h, const char* data, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(data[i]);
    h *= 0x100000001b3ull;
  }
}

std::filesystem::path stamp_path(const PlanStage& stage, const std::filesystem::path& dir) {
  return dir / ".stamps" / stage.name;
}

}  // namespace

std::string stage_fingerprint(const PlanStage& stage) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  mix(h, stage.name.data(), stage.name.size() + 1);
  for (const std::string& a : stage.arguments) mix(h, a.data(), a.size() + 1);
  std::vector<char> buffer(1 << 20);
  for (const auto& input : stage.inputs) {
    std::ifstream in(input, std::ios::binary);
    if (!in) throw IoError(input.string() + ": cannot read stage input: " + std::strerror(errno));
    while (in) {
      in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
      mix(h, buffer.data(), static_cast<std::size_t>(in.gcount()));
    }
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

bool stage_is_current(const PlanStage& stage, const std::filesystem::path& dir,
                      const std::string& fingerprint) {
  std::ifstream in(stamp_path(stage, dir));
  std::string recorded;
  if (!(in >> recorded) || recorded != fingerprint) return false;
  for (const auto& output : stage.outputs)
    if (!std::filesystem::exists(output)) return false;
  return true;
}

void stamp_stage(const PlanStage& stage, const std::filesystem::path& dir,
                 const std::string& fingerprint) {
  const std::filesystem::path path = stamp_path(stage, dir);
  std::filesystem::create_directories(path.parent_path());
  write_file_atomically(path, fingerprint + "\n");
}

}  // namespace flexcast
