#include "planner/extraction/piece_remesh.h"

#include <algorithm>
#include <numeric>
#include <string>
#include <unordered_map>

#include "planner/errors.h"
#include "planner/mesh/edge_key.h"

namespace flexcast {
namespace {

// Edge-to-faces map of a triangle soup under midpoint splits (at most two faces per edge).
class Refiner {
 public:
  explicit Refiner(PieceRemeshResult& out) : out_(out) {
    for (std::uint32_t f = 0; f < out_.mesh.triangles.size(); ++f) attach(f);
  }

  // Splits every edge longer than `limit`, longest first, in passes until none is left.
  void refine(double limit, std::size_t max_faces) {
    const double limit_sq = limit * limit;
    for (;;) {
      std::vector<std::pair<double, std::uint64_t>> longer;
      for (const auto& [key, faces] : edges_) {
        const double sq = length_sq(key);
        if (sq > limit_sq) longer.emplace_back(sq, key);
      }
      if (longer.empty()) return;
      std::sort(longer.begin(), longer.end(), [](const auto& a, const auto& b) {
        return a.first != b.first ? a.first > b.first : a.second < b.second;
      });
      for (const auto& [sq, key] : longer) {
        if (out_.mesh.triangles.size() + 2 > max_faces) return;
        if (edges_.count(key)) split(key);
      }
    }
  }

 private:
  double length_sq(std::uint64_t key) const {
    const auto a = static_cast<std::uint32_t>(key >> 32), b = static_cast<std::uint32_t>(key);
    return (out_.mesh.positions[a] - out_.mesh.positions[b]).squaredNorm();
  }
  void attach(std::uint32_t f) {
    const Triangle& t = out_.mesh.triangles[f];
    for (int k = 0; k < 3; ++k) edges_[edge_key(t[k], t[(k + 1) % 3])].push_back(f);
  }
  void detach(std::uint32_t f) {
    const Triangle& t = out_.mesh.triangles[f];
    for (int k = 0; k < 3; ++k) {
      const auto it = edges_.find(edge_key(t[k], t[(k + 1) % 3]));
      auto& list = it->second;
      list.erase(std::find(list.begin(), list.end(), f));
      if (list.empty()) edges_.erase(it);
    }
  }
  void split(std::uint64_t key) {
    const auto a = static_cast<std::uint32_t>(key >> 32), b = static_cast<std::uint32_t>(key);
    const auto m = static_cast<std::uint32_t>(out_.mesh.positions.size());
    out_.mesh.positions.push_back(0.5 * (out_.mesh.positions[a] + out_.mesh.positions[b]));
    const std::vector<std::uint32_t> faces = edges_.at(key);
    for (const std::uint32_t f : faces) {
      detach(f);
      Triangle t = out_.mesh.triangles[f];
      int k = 0;
      while (!((t[k] == a && t[(k + 1) % 3] == b) || (t[k] == b && t[(k + 1) % 3] == a))) ++k;
      const std::uint32_t x = t[k], y = t[(k + 1) % 3], c = t[(k + 2) % 3];
      out_.mesh.triangles[f] = {x, m, c};
      const auto g = static_cast<std::uint32_t>(out_.mesh.triangles.size());
      out_.mesh.triangles.push_back({m, y, c});
      out_.source_face.push_back(out_.source_face[f]);
      attach(f);
      attach(g);
    }
  }

  PieceRemeshResult& out_;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> edges_;
};

}  // namespace

PieceRemeshResult remesh_piece(const IndexedMesh& piece, const PieceRemeshOptions& options) {
  if (options.target_edge_mm < 0)
    throw UsageError("target edge length must be positive (or 0 to keep the triangles), got " +
                     std::to_string(options.target_edge_mm));
  PieceRemeshResult out;
  out.mesh = piece;
  out.source_face.resize(piece.triangles.size());
  std::iota(out.source_face.begin(), out.source_face.end(), 0u);
  if (options.target_edge_mm > 0)
    Refiner(out).refine(options.target_edge_mm * 4.0 / 3.0, options.max_faces);
  return out;
}

}  // namespace flexcast
