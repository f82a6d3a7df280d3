#pragma once
// The recipe stage (`flexmold recipe flexmold.json|flexmold.stl -o recipe.json [--resin NAME]
// ...`): the casting recipe of a mold from its flexmold.json and the resin library.
// run_recipe_stage is the library call (`plan` uses it); run_recipe_command parses the command line
// into RecipeStageOptions and runs it.

#include <cstdio>
#include <filesystem>

#include "planner/recipe/casting_recipe.h"

namespace flexcast {

/// Options of the recipe stage: its files and the recipe's options (defaults in RecipeOptions).
struct RecipeStageOptions {
  std::filesystem::path summary;  ///< flexmold.json (or the mold, whose flexmold.json is used)
  std::filesystem::path output;   ///< recipe.json to write
  std::filesystem::path resins;   ///< more resins, added to the bundled library (empty: none)
  RecipeOptions recipe;           ///< resin, waste, pour rate, tilt
  std::FILE* report = nullptr;    ///< the result for people (stdout in the CLI; nullptr: none)
};

/// The resin library a recipe stage with `resins` reads: the bundled one, plus that file.
ResinLibrary recipe_resin_library(const std::filesystem::path& resins);

/// Runs the recipe stage; returns the recipe written.
CastingRecipe run_recipe_stage(const RecipeStageOptions& options);

}  // namespace flexcast

namespace flexcast::cli {

/// Runs the recipe subcommand on argv[first..]; returns the process exit code (0 or 1).
int run_recipe_command(int argc, char** argv, int first);

}  // namespace flexcast::cli
