#pragma once
// The casting-material library (data/resins/resins.json, extendable with the user's own file):
// mix ratios, mixed density, pot life and demold time, each with the data sheet it came from.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace flexcast {

/// One two-part casting material; part A and part B as the maker names them.
struct Resin {
  std::string name;                ///< e.g. "Smooth-Cast 300"
  std::string maker;               ///< e.g. "Smooth-On"
  std::string kind;                ///< "urethane", "gypsum", ...
  std::string part_a = "A";        ///< what part A is ("A", "powder")
  std::string part_b = "B";        ///< what part B is ("B", "water")
  double ratio_volume_a = 0;       ///< A:B by volume (derived from the densities when not given)
  double ratio_volume_b = 0;       ///< A:B by volume
  bool metered_by_volume = false;  ///< the maker gives a volume ratio: a meter-mix pump can dose it
  double ratio_weight_a = 0;       ///< A:B by weight
  double ratio_weight_b = 0;       ///< A:B by weight
  double mixed_density_g_per_ml = 0;  ///< density of the mix
  double density_a_g_per_ml = 0;      ///< part A, derived from the ratios and the mixed density
  double density_b_g_per_ml = 0;      ///< part B, derived (or given, for gypsum's water)
  double pot_life_s = 0;              ///< working time from the start of mixing
  double demold_s = 0;                ///< time until the cast can come out
  double mixing_s = 0;                ///< time the maker's instructions take to mix
  std::string source;                 ///< data sheet the numbers come from
};

/// A set of resins by name.
struct ResinLibrary {
  std::vector<Resin> resins;  ///< in file order; later files replace entries of the same name
  /// The resin called `name` (case-insensitive); UsageError listing the known names otherwise.
  const Resin& find(const std::string& name) const;
};

/// The library shipped with the repository (data/resins/resins.json).
std::filesystem::path bundled_resin_library_path();

/// Reads one library file and merges it over `base`; IoError if unreadable, InvalidMesh-style
/// errors (UsageError) naming the resin and key if malformed or inconsistent.
ResinLibrary read_resin_library(const std::filesystem::path& path, ResinLibrary base = {});

}  // namespace flexcast
